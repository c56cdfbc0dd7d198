/* The rig's side of the protocol (docs/protocol.md, sections 3 and 4), run from the main loop:
 * frames in, the state machine, replies, sample batches and statuses out. */
#ifndef WPG_FW_RIG_H
#define WPG_FW_RIG_H

#include <stdint.h>

/* What this rig announces in its HelloReply (docs/firmware.md, "Limits"). */
#define RIG_SAMPLE_RATE_HZ 1000.0
#define RIG_PLATE_MASS_KG 0.515
#define RIG_LEVER_RADIUS_M 0.36
#define RIG_MAX_ABS_Z_M 0.05
#define RIG_MAX_ABS_VELOCITY_M_S 1.0
#define RIG_MAX_ABS_ACCELERATION_M_S2 40.0
#define RIG_MIN_PERIOD_S 0.2
#define RIG_MAX_PERIOD_S 4.0
#define RIG_MAX_PERIODS 10000
#define RIG_MAX_TRAJECTORY_SAMPLES 4000u /* RIG_MAX_PERIOD_S at RIG_SAMPLE_RATE_HZ */
/* Status period [ms] (the host's silence timeout is 250 ms). */
#define RIG_STATUS_PERIOD_MS 20u
/* Console telemetry period [ms]. */
#define RIG_TELEMETRY_PERIOD_MS 500u

void rig_receive(uint8_t byte);
/* Streams batches, sends statuses, reports the loop's trips and the telemetry. */
void rig_poll(void);

#endif
