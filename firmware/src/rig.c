#include "rig.h"

#include <string.h>

#include "control.h"
#include "hal.h"
#include "text.h"
#include "wire.h"

#define VERSION 2u

enum { /* message types */
       T_HELLO = 0x01,
       T_BEGIN = 0x02,
       T_CHUNK = 0x03,
       T_START = 0x04,
       T_STOP = 0x05,
       T_ESTOP = 0x06,
       T_CLEAR = 0x07,
       T_HEARTBEAT = 0x08,
       T_RESEND = 0x09,
       T_HELLO_REPLY = 0x81,
       T_ACK = 0x82,
       T_NACK = 0x83,
       T_STATUS = 0x84,
       T_BATCH = 0x85
};

enum { /* Nack codes */
       N_BAD_MESSAGE = 1,
       N_BUSY = 2,
       N_FAULT_LATCHED = 3,
       N_NO_TRAJECTORY = 4,
       N_CHECKSUM = 5,
       N_LIMIT_VIOLATION = 6,
       N_TOO_LARGE = 7,
       N_OUT_OF_ORDER = 8,
       N_NOT_RECOVERABLE = 9
};

enum { S_IDLE = 0, S_RUNNING = 1, S_FAULT = 2 };
enum { /* wire fault codes: wpg::RigFaultCode + 1 */
       F_NONE = 0,
       F_TIMEOUT = 1,
       F_COMMUNICATION = 2,
       F_TRACKING_ERROR = 3,
       F_OVERLOAD = 4,
       F_EMERGENCY_STOP = 5,
       F_HARDWARE = 6
};

#define SNAPSHOT_SIZE 11u

/* Receiving. */
static uint8_t s_in[WIRE_MAX_ENCODED];
static uint32_t s_in_len;
static bool s_in_overflow;
static uint8_t s_frame[WIRE_MAX_FRAME];
static uint32_t s_bad_frames;

/* Sending: the frame is built in place, payload at s_out + 5. */
static uint8_t s_out[WIRE_MAX_FRAME];
static uint8_t s_wire[WIRE_MAX_ENCODED];
static uint32_t s_seq;

/* The session. */
static bool s_session;
static uint32_t s_last_command;
static bool s_have_reply;
static uint8_t s_reply_type;
static uint8_t s_reply[17u + WIRE_MAX_DETAIL];
static uint32_t s_reply_len;
static uint32_t s_next_status_ms, s_next_telemetry_ms;
static uint32_t s_watchdog_ms = 200;

/* The state machine. */
static uint8_t s_state = S_IDLE;
static uint8_t s_fault = F_NONE;
static bool s_recoverable;
static text s_detail;
static bool s_drive_cut; /* by an emergency stop or a tracking error: only ClearFault restores it */

/* The upload and the run. */
static double s_upload[RIG_MAX_TRAJECTORY_SAMPLES];
static uint32_t s_upload_size, s_received, s_upload_crc;
static double s_upload_period_s;
static uint32_t s_run_seq, s_run_samples, s_next_sample;

/* ----- sending ----- */

static uint8_t* payload(void) {
  return s_out + 5;
}

static void send(uint8_t type, uint32_t len) {
  s_out[0] = type;
  wire_put_u32(s_out + 1, ++s_seq);
  uint16_t crc = wire_crc16(0xFFFFu, s_out, 5u + len);
  const uint8_t extra = wire_crc_extra(type);
  crc = wire_crc16(crc, &extra, 1);
  wire_put_u16(s_out + 5 + len, crc);
  hal_link_write(s_wire, wire_cobs_encode(s_out, 7u + len, s_wire));
}

static void put_snapshot(uint8_t* at) {
  at[0] = s_state;
  at[1] = s_fault;
  at[2] = s_recoverable ? 1u : 0u;
  wire_put_f64(at + 3, control_held_z_m());
}

static void send_status(void) {
  uint8_t* p = payload();
  put_snapshot(p);
  wire_put_u32(p + 11, s_run_seq);
  wire_put_u32(p + 15, control_recorded());
  wire_put_f64(p + 19, s_run_seq != 0 ? control_start_time_s() : 0.0);
  const uint32_t len = s_fault != F_NONE ? s_detail.len : 0u;
  p[27] = (uint8_t)len;
  memcpy(p + 28, s_detail.chars, len);
  send(T_STATUS, 28u + len);
  s_next_status_ms = control_now_ms() + RIG_STATUS_PERIOD_MS;
}

/* Sends the held samples [first, first + count) of the run as batches; returns the samples sent. */
static uint32_t send_samples(uint32_t first, uint32_t count) {
  uint32_t sent = 0;
  while (sent < count) {
    uint8_t* p = payload();
    uint32_t n = 0;
    control_sample s;
    while (n < WIRE_MAX_BATCH_SAMPLES && sent + n < count &&
           control_sample_at(first + sent + n, &s)) {
      uint8_t* at = p + 9 + 32u * n;
      wire_put_f64(at, s.z_command_m);
      wire_put_f64(at + 8, s.z_measured_m);
      wire_put_f64(at + 16, s.x_rad);
      wire_put_f64(at + 24, s.force_n);
      ++n;
    }
    if (n == 0)
      break;
    wire_put_u32(p, s_run_seq);
    wire_put_u32(p + 4, first + sent);
    p[8] = (uint8_t)n;
    send(T_BATCH, 9u + 32u * n);
    sent += n;
  }
  return sent;
}

/* ----- replies, kept for a retried command ----- */

static void keep_reply(uint8_t type, uint32_t len) {
  s_reply_type = type;
  s_reply_len = len;
  memcpy(s_reply, payload(), len);
}

static void ack(uint32_t seq) {
  wire_put_u32(payload(), seq);
  put_snapshot(payload() + 4);
  keep_reply(T_ACK, 4u + SNAPSHOT_SIZE);
}

static void nack(uint32_t seq, uint8_t code, const text* detail) {
  uint8_t* p = payload();
  wire_put_u32(p, seq);
  p[4] = code;
  put_snapshot(p + 5);
  p[16] = (uint8_t)detail->len;
  memcpy(p + 17, detail->chars, detail->len);
  keep_reply(T_NACK, 17u + detail->len);
}

static void nack_text(uint32_t seq, uint8_t code, const char* detail) {
  text t;
  text_clear(&t);
  text_add(&t, detail);
  nack(seq, code, &t);
}

/* ----- faults ----- */

typedef enum { STOP_PARK, STOP_CUT, STOP_DONE } stop_how;

/* Latches a fault: stops the motion as `how` says (an emergency stop cuts the drive whatever is
 * latched already), keeps the first fault's text, discards the upload and reports the new state
 * at once. */
static void latch(uint8_t code, bool recoverable, const text* detail, stop_how how) {
  if (how == STOP_CUT) {
    control_cut();
    s_drive_cut = true;
  } else if (how == STOP_PARK && s_state != S_FAULT && !s_drive_cut) {
    control_park();
  }
  if (s_state != S_FAULT) {
    s_fault = code;
    s_recoverable = recoverable;
    s_detail = *detail;
  }
  s_state = S_FAULT;
  s_upload_size = 0;
  s_received = 0;
  send_status();
}

/* ----- check_trajectory (docs/protocol.md, section 4, "Start") ----- */

static double absd(double v) {
  return v < 0.0 ? -v : v;
}

static bool finite(double v) {
  uint64_t bits;
  memcpy(&bits, &v, sizeof bits);
  return ((bits >> 52) & 0x7FFu) != 0x7FFu;
}

/* Setpoints in a period of `period_s`, or 0 if it is not a whole number (to 1e-9 relative)
 * between 1 and 2^40. */
static uint64_t samples_per_period(double period_s) {
  const double n = period_s * RIG_SAMPLE_RATE_HZ;
  if (!(n >= 0.5 && n < 1099511627776.5))
    return 0;
  const double rounded = (double)(uint64_t)(n + 0.5);
  return absd(n - rounded) <= 1e-9 * rounded ? (uint64_t)rounded : 0;
}

static void field(text* t, const char* name, double value, const char* rule, double bound,
                  const char* unit) {
  text_add(t, "rig: ");
  text_add(t, name);
  text_add(t, " = ");
  text_add_f64(t, value);
  text_add(t, " breaks ");
  text_add(t, rule);
  text_add_f64(t, bound);
  text_add(t, unit);
}

static void setpoint_field(text* t, const char* what, uint32_t i, double value, const char* rule,
                           double bound, const char* unit) {
  text_add(t, "rig: ");
  text_add(t, what);
  text_add(t, "setpoints[");
  text_add_u32(t, i);
  text_add(t, "] = ");
  text_add_f64(t, value);
  text_add(t, " breaks ");
  text_add(t, rule);
  text_add_f64(t, bound);
  text_add(t, unit);
}

/* The checks of wpg::check_trajectory, in its order; false with the reason in `why`. */
static bool check_trajectory(const double* z, uint32_t count, double period_s, int32_t settling,
                             int32_t periods, double held_z_m, text* why) {
  text_clear(why);
  if (!(period_s >= RIG_MIN_PERIOD_S && period_s <= RIG_MAX_PERIOD_S)) {
    field(why, "period_s", period_s,
          "limits.min_period_s <= period_s <= limits.max_period_s = ", RIG_MAX_PERIOD_S, " s");
    return false;
  }
  if (periods < 1 || settling < 0 || periods > RIG_MAX_PERIODS - settling) {
    text_add(why, "rig: periods ");
    text_add_i32(why, periods);
    text_add(why, " and settling_periods ");
    text_add_i32(why, settling);
    text_add(why, " break 1 <= periods, 0 <= settling_periods, their sum <= limits.max_periods = ");
    text_add_i32(why, RIG_MAX_PERIODS);
    return false;
  }
  const uint64_t n = samples_per_period(period_s);
  if (n != count) {
    field(why, "samples", (double)count,
          "period_s * sample_rate_hz, a whole number = ", period_s * RIG_SAMPLE_RATE_HZ, "");
    return false;
  }
  const double eps = 2.220446049250313e-16;
  for (uint32_t i = 0; i < count; ++i) {
    if (!finite(z[i]) || !(absd(z[i]) <= RIG_MAX_ABS_Z_M + 8.0 * eps * RIG_MAX_ABS_Z_M)) {
      setpoint_field(why, "|", i, z[i], "| <= limits.max_abs_z_m = ", RIG_MAX_ABS_Z_M, " m");
      return false;
    }
  }
  const double fs = RIG_SAMPLE_RATE_HZ;
  const double start_velocity = (z[0] - held_z_m) * fs;
  if (!(absd(start_velocity) <= RIG_MAX_ABS_VELOCITY_M_S)) {
    field(why, "(setpoints[0] - held z) * f_s", start_velocity,
          "limits.max_abs_velocity_m_s = ", RIG_MAX_ABS_VELOCITY_M_S,
          " m/s; start the trajectory where the rig holds the heave");
    return false;
  }
  for (uint32_t i = 0; i < count; ++i) {
    const double prev = z[(i + count - 1u) % count];
    const double next = z[(i + 1u) % count];
    const double velocity = (next - z[i]) * fs;
    if (!(absd(velocity) <= RIG_MAX_ABS_VELOCITY_M_S)) {
      setpoint_field(why, "velocity after ", i, velocity,
                     "limits.max_abs_velocity_m_s = ", RIG_MAX_ABS_VELOCITY_M_S, " m/s");
      return false;
    }
    const double acceleration = (next - 2.0 * z[i] + prev) * fs * fs;
    if (!(absd(acceleration) <= RIG_MAX_ABS_ACCELERATION_M_S2)) {
      setpoint_field(why, "acceleration at ", i, acceleration,
                     "limits.max_abs_acceleration_m_s2 = ", RIG_MAX_ABS_ACCELERATION_M_S2,
                     " m/s^2");
      return false;
    }
  }
  return true;
}

/* ----- commands ----- */

static void hello(uint32_t seq, const uint8_t* p) {
  const uint16_t watchdog_ms = wire_get_u16(p + 2);
  s_watchdog_ms = watchdog_ms > 0 ? watchdog_ms : 1u;
  control_set_watchdog_ms(s_watchdog_ms);
  s_session = true;
  s_last_command = seq;
  s_have_reply = false;
  s_run_seq = 0; /* a new session: the run ids of earlier ones mean nothing to it */
  uint8_t* r = payload();
  wire_put_u16(r, VERSION);
  wire_put_u32(r + 2, wire_get_u32(p + 4));
  const double info[8] = {RIG_SAMPLE_RATE_HZ,       RIG_PLATE_MASS_KG,
                          RIG_LEVER_RADIUS_M,       RIG_MAX_ABS_Z_M,
                          RIG_MAX_ABS_VELOCITY_M_S, RIG_MAX_ABS_ACCELERATION_M_S2,
                          RIG_MIN_PERIOD_S,         RIG_MAX_PERIOD_S};
  for (int i = 0; i < 8; ++i)
    wire_put_f64(r + 6 + 8 * i, info[i]);
  wire_put_u32(r + 70, (uint32_t)RIG_MAX_PERIODS);
  wire_put_u32(r + 74, RIG_MAX_TRAJECTORY_SAMPLES);
  put_snapshot(r + 78);
  send(T_HELLO_REPLY, 89);
}

static void resend(const uint8_t* p) {
  const uint32_t run = wire_get_u32(p);
  if (run == 0 || run != s_run_seq)
    return; /* a run this session does not hold */
  const uint32_t first = wire_get_u32(p + 4), count = wire_get_u32(p + 8);
  const uint32_t sent = s_next_sample; /* as far as it has recorded them: sent so far */
  if (first >= sent)
    return;
  const uint32_t end = count > sent - first ? sent : first + count;
  /* Samples older than the ring are no longer held: send what is, from the oldest held on. */
  const uint32_t recorded = control_recorded();
  const uint32_t oldest = recorded > CONTROL_RING ? recorded - CONTROL_RING : 0u;
  const uint32_t from = first > oldest ? first : oldest;
  if (from < end)
    (void)send_samples(from, end - from);
}

/* Executes a new command and keeps its reply; true if it began a run. */
static bool execute(uint8_t type, uint32_t seq, const uint8_t* p) {
  text why;
  if (type == T_STOP) {
    if (s_state != S_FAULT)
      s_state = S_IDLE;
    if (!s_drive_cut)
      control_park();
    ack(seq);
    return false;
  }
  if (type == T_ESTOP) {
    text_clear(&why);
    text_add(&why, "rig: emergency stop requested by the host");
    latch(F_EMERGENCY_STOP, false, &why, STOP_CUT);
    ack(seq);
    return false;
  }
  if (type == T_CLEAR) {
    if (s_state == S_FAULT) {
      if (!s_recoverable && s_fault != F_EMERGENCY_STOP) {
        nack(seq, N_NOT_RECOVERABLE, &s_detail);
        return false;
      }
      s_fault = F_NONE;
      s_recoverable = false;
      text_clear(&s_detail);
      s_state = S_IDLE;
      s_drive_cut = false;
      control_park();
    }
    ack(seq);
    return false;
  }
  if (s_state == S_RUNNING) {
    nack_text(seq, N_BUSY, "rig: running; stop first");
    return false;
  }
  if (s_state == S_FAULT) {
    nack(seq, N_FAULT_LATCHED, &s_detail);
    return false;
  }
  if (type == T_BEGIN) {
    const uint32_t samples = wire_get_u32(p + 8);
    s_upload_size = 0;
    if (samples == 0 || samples > RIG_MAX_TRAJECTORY_SAMPLES) {
      nack_text(seq, N_TOO_LARGE, "rig: a trajectory holds 1 to 4000 samples");
      return false;
    }
    s_upload_period_s = wire_get_f64(p);
    s_upload_size = samples;
    s_upload_crc = wire_get_u32(p + 12);
    s_received = 0;
    ack(seq);
    return false;
  }
  if (type == T_CHUNK) {
    const uint32_t offset = wire_get_u32(p);
    const uint32_t count = p[4];
    if (s_upload_size == 0) {
      nack_text(seq, N_NO_TRAJECTORY, "rig: chunk without trajectory_begin");
      return false;
    }
    if (offset != s_received || count > s_upload_size - s_received) {
      text_clear(&why);
      text_add(&why, "rig: expected the chunk at offset ");
      text_add_u32(&why, s_received);
      nack(seq, N_OUT_OF_ORDER, &why);
      return false;
    }
    for (uint32_t k = 0; k < count; ++k)
      s_upload[s_received + k] = wire_get_f64(p + 5 + 8 * k);
    s_received += count;
    ack(seq);
    return false;
  }
  /* T_START */
  if (s_upload_size == 0 || s_received != s_upload_size) {
    nack_text(seq, N_NO_TRAJECTORY, "rig: start without a complete upload");
    return false;
  }
  const uint32_t n = s_upload_size;
  s_upload_size = 0; /* one upload, one run */
  uint32_t crc = 0xFFFFFFFFu;
  for (uint32_t i = 0; i < n; ++i) {
    uint8_t le[8];
    wire_put_f64(le, s_upload[i]);
    crc = wire_crc32_update(crc, le, 8);
  }
  if ((crc ^ 0xFFFFFFFFu) != s_upload_crc) {
    nack_text(seq, N_CHECKSUM, "rig: the trajectory's CRC-32 does not match");
    return false;
  }
  const int32_t settling = (int32_t)wire_get_u32(p), periods = (int32_t)wire_get_u32(p + 4);
  if (!check_trajectory(s_upload, n, s_upload_period_s, settling, periods, control_held_z_m(),
                        &why)) {
    nack(seq, N_LIMIT_VIOLATION, &why);
    return false;
  }
  s_run_seq = seq;
  s_run_samples = n * (uint32_t)periods;
  s_next_sample = 0;
  control_start(s_upload, n, (uint32_t)settling, (uint32_t)periods);
  s_state = S_RUNNING;
  ack(seq);
  return true;
}

/* The exact payload length of a host frame, or -1 for a type the host never sends; a chunk's
 * count must be 1..64. */
static int32_t expected_length(uint8_t type, const uint8_t* p, uint32_t len) {
  switch (type) {
    case T_HELLO:
    case T_START:
      return 8;
    case T_BEGIN:
      return 16;
    case T_CHUNK:
      if (len < 5 || p[4] == 0 || p[4] > WIRE_MAX_CHUNK_SAMPLES)
        return -1;
      return 5 + 8 * p[4];
    case T_STOP:
    case T_ESTOP:
    case T_CLEAR:
    case T_HEARTBEAT:
      return 0;
    case T_RESEND:
      return 12;
    default:
      return -1;
  }
}

static void handle(uint8_t type, uint32_t seq, const uint8_t* p) {
  control_feed();
  if (type == T_HELLO) {
    hello(seq, p);
    return;
  }
  if (!s_session || type == T_HEARTBEAT)
    return; /* nothing before a Hello; heartbeats only feed the watchdog */
  if (type == T_RESEND) {
    resend(p);
    return;
  }
  if (s_have_reply && seq == s_last_command) {
    memcpy(payload(), s_reply, s_reply_len); /* a retry: answer again, do not act again */
    send(s_reply_type, s_reply_len);
    return;
  }
  if (s_have_reply && seq < s_last_command)
    return; /* stale */
  s_last_command = seq;
  const bool started = execute(type, seq, p);
  s_have_reply = true;
  memcpy(payload(), s_reply, s_reply_len);
  send(s_reply_type, s_reply_len);
  if (started)
    send_status();
}

static void frame_complete(void) {
  const int32_t n = wire_cobs_decode(s_in, s_in_len, s_frame, sizeof s_frame);
  if (n < (int32_t)WIRE_MIN_FRAME) {
    ++s_bad_frames;
    return;
  }
  const uint32_t len = (uint32_t)n - WIRE_MIN_FRAME;
  const uint8_t type = s_frame[0];
  uint16_t crc = wire_crc16(0xFFFFu, s_frame, (uint32_t)n - 2u);
  const uint8_t extra = wire_crc_extra(type);
  crc = wire_crc16(crc, &extra, 1);
  if (crc != wire_get_u16(s_frame + n - 2) ||
      expected_length(type, s_frame + 5, len) != (int32_t)len) {
    ++s_bad_frames;
    return;
  }
  handle(type, wire_get_u32(s_frame + 1), s_frame + 5);
}

void rig_receive(uint8_t byte) {
  if (byte != 0x00) {
    if (s_in_len < sizeof s_in)
      s_in[s_in_len++] = byte;
    else
      s_in_overflow = true;
    return;
  }
  if (s_in_len > 0 && !s_in_overflow)
    frame_complete();
  else if (s_in_overflow)
    ++s_bad_frames;
  s_in_len = 0;
  s_in_overflow = false;
}

/* ----- the main loop's share ----- */

/* Latches the fault of a trip of the loop, which has already stopped the motion. */
static void report_trip(void) {
  const control_trip trip = control_take_trip();
  if (trip == CONTROL_TRIP_NONE)
    return;
  text why;
  text_clear(&why);
  if (trip == CONTROL_TRIP_WATCHDOG) {
    text_add(&why, "rig: watchdog: no frame from the host for ");
    text_add_u32(&why, s_watchdog_ms);
    text_add(&why, " ms; motion stopped");
    latch(F_COMMUNICATION, true, &why, STOP_DONE);
  } else {
    text_add(&why, "rig: tracking error above 0.01 m; drive cut");
    s_drive_cut = true;
    latch(F_TRACKING_ERROR, true, &why, STOP_DONE);
  }
}

static void telemetry(void) {
  const control_stats st = control_read_stats();
  text t;
  text_clear(&t);
  text_add(&t, "wpg-fw ticks=");
  text_add_u32(&t, st.ticks);
  text_add(&t, " max_tick_cycles=");
  text_add_u32(&t, st.max_tick_cycles);
  text_add(&t, " max_entry_cycles=");
  text_add_u32(&t, st.max_entry_cycles);
  text_add(&t, " overruns=");
  text_add_u32(&t, st.overruns);
  text_add(&t, " stack_peak_bytes=");
  text_add_u32(&t, hal_stack_peak_bytes());
  text_add(&t, " stack_bytes=");
  text_add_u32(&t, hal_stack_size_bytes());
  text_add(&t, " bad_frames=");
  text_add_u32(&t, s_bad_frames);
  text_add(&t, " rx_overflows=");
  text_add_u32(&t, hal_link_overflows());
  text_add(&t, "\n");
  hal_console_write(t.chars);
}

/* Streams the run's new samples in batches of 30 (the last one shorter), and ends the run once
 * all are sent. */
static void stream(void) {
  const uint32_t recorded = control_recorded();
  if (recorded - s_next_sample > CONTROL_RING) {
    text why;
    text_clear(&why);
    text_add(&why, "rig: the link fell behind the samples (ring of 512 overrun)");
    latch(F_COMMUNICATION, true, &why, STOP_PARK);
    return;
  }
  while (recorded - s_next_sample >= WIRE_MAX_BATCH_SAMPLES ||
         (recorded == s_run_samples && s_next_sample < recorded)) {
    const uint32_t n = recorded - s_next_sample;
    s_next_sample +=
        send_samples(s_next_sample, n < WIRE_MAX_BATCH_SAMPLES ? n : WIRE_MAX_BATCH_SAMPLES);
  }
  if (s_next_sample == s_run_samples && !control_running()) {
    s_state = S_IDLE;
    send_status();
  }
}

void rig_poll(void) {
  report_trip();
  if (s_state == S_RUNNING)
    stream();
  const uint32_t now = control_now_ms();
  if (s_session && (int32_t)(now - s_next_status_ms) >= 0)
    send_status();
  if ((int32_t)(now - s_next_telemetry_ms) >= 0) {
    s_next_telemetry_ms = now + RIG_TELEMETRY_PERIOD_MS;
    telemetry();
  }
}
