/* The 1 kHz control and sampling loop (control_tick(), from the SysTick interrupt): plays the
 * uploaded trajectory through the heave's position loop, records one sample per tick into a
 * ring, parks the heave, and trips on the host watchdog and on tracking errors. The protocol
 * side (rig.c) calls the other functions with interrupts enabled; each takes care of its own
 * exclusion. */
#ifndef WPG_FW_CONTROL_H
#define WPG_FW_CONTROL_H

#include <stdbool.h>
#include <stdint.h>

/* Samples kept for streaming and Resend (the last CONTROL_RING recorded). */
#define CONTROL_RING 512u

typedef struct {
  double z_command_m, z_measured_m, x_rad, force_n;
} control_sample;

/* Faults the loop trips by itself: it has stopped the motion when it reports one. */
typedef enum {
  CONTROL_TRIP_NONE = 0,
  CONTROL_TRIP_WATCHDOG,
  CONTROL_TRIP_TRACKING,
} control_trip;

void control_init(void);
void control_tick(void);

/* Starts playing `n` setpoints for settling + periods periods (once the heave has parked). */
void control_start(const double* setpoints, uint32_t n, uint32_t settling, uint32_t periods);
/* Ends any run and parks the heave at 0 along a velocity-limited ramp. */
void control_park(void);
/* Ends any run and cuts the drive at once; control_park() restores it. */
void control_cut(void);

void control_set_watchdog_ms(uint32_t ms);
/* A valid frame came from the host. */
void control_feed(void);

/* Milliseconds since start. */
uint32_t control_now_ms(void);
/* Whether a run is being played (parking before it included). */
bool control_running(void);
/* Samples recorded so far in the current or last run. */
uint32_t control_recorded(void);
/* Recorded index of the first sample of the run, on the rig's clock [s]. */
double control_start_time_s(void);
/* Copies recorded sample `index` of the current or last run; false if it is not (or no longer)
 * held. */
bool control_sample_at(uint32_t index, control_sample* out);
/* The trip the loop latched since the last call, if any. */
control_trip control_take_trip(void);
/* Where the next run must start: where the heave is held, or the park (0) it is on its way to
 * or will go to once a cut drive is restored. */
double control_held_z_m(void);

typedef struct {
  uint32_t ticks;            /* ticks run */
  uint32_t max_tick_cycles;  /* longest control_tick, entry to exit, in SysTick counts */
  uint32_t max_entry_cycles; /* longest wait from the SysTick wrap to control_tick's start */
  uint32_t overruns;         /* ticks that ended after the next one was due */
} control_stats;
control_stats control_read_stats(void);

#endif
