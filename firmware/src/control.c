#include "control.h"

#include "hal.h"

/* The position loop: a PD on the heave with acceleration feed-forward, for the simulated drive's
 * moving mass; gains for a 20 Hz closed-loop bandwidth, well inside the 1 kHz rate. */
#define MOVING_MASS_KG 2.0
#define BANDWIDTH_RAD_S 125.0
#define KP (MOVING_MASS_KG * BANDWIDTH_RAD_S * BANDWIDTH_RAD_S)
#define KD (2.0 * 0.8 * BANDWIDTH_RAD_S * MOVING_MASS_KG)
#define MAX_FORCE_N 400.0
/* Parking speed [m/s]: 0.05 m takes 0.2 s. */
#define PARK_SPEED_M_S 0.25
/* A run that drifts further than this from its command is cut (tracking_error). */
#define MAX_TRACKING_ERROR_M 0.01

typedef enum { MODE_HOLD, MODE_PARK, MODE_PLAY, MODE_CUT } mode_t;

static const double* s_setpoints;
static uint32_t s_n, s_total, s_settling_samples, s_played;
static volatile mode_t s_mode = MODE_HOLD;
static volatile bool s_running, s_play_after_park;
static volatile uint32_t s_now_ms, s_last_feed_ms, s_watchdog_ms = 200;
static volatile uint32_t s_recorded;
static volatile double s_start_time_s, s_held_z_m;
static volatile control_trip s_trip;
static double s_ref_z_m, s_last_z_m;
static control_sample s_ring[CONTROL_RING];
static control_stats s_stats;

static double absd(double v) {
  return v < 0.0 ? -v : v;
}

void control_init(void) {
  hal_sensors s;
  hal_plant_read(&s);
  s_last_z_m = s.z_m;
  s_ref_z_m = s.z_m;
  s_held_z_m = 0.0;
  s_mode = MODE_PARK;
}

/* Ends the run in the tick (interrupts off or inside the tick). */
static void end_run(void) {
  s_running = false;
  s_play_after_park = false;
}

static void trip(control_trip why, mode_t mode) {
  end_run();
  s_trip = why;
  s_mode = mode;
  s_held_z_m = 0.0; /* the next run starts from the park, once the fault is cleared */
}

void control_tick(void) {
  const uint32_t entry_cycles = hal_tick_cycles();
  const double fs = (double)HAL_TICK_HZ;
  ++s_now_ms;
  hal_sensors s;
  hal_plant_read(&s);
  const double v = (s.z_m - s_last_z_m) * fs;
  s_last_z_m = s.z_m;
  if (s_running && s_now_ms - s_last_feed_ms > s_watchdog_ms)
    trip(CONTROL_TRIP_WATCHDOG, MODE_PARK);
  double ref_v = 0.0, ref_a = 0.0;
  if (s_mode == MODE_PARK) {
    const double step = PARK_SPEED_M_S / fs;
    if (absd(s_ref_z_m) <= step) {
      s_ref_z_m = 0.0;
      s_mode = s_play_after_park ? MODE_PLAY : MODE_HOLD;
      s_play_after_park = false;
    } else {
      ref_v = s_ref_z_m > 0.0 ? -PARK_SPEED_M_S : PARK_SPEED_M_S;
      s_ref_z_m += ref_v / fs;
    }
  }
  if (s_mode == MODE_PLAY) {
    const uint32_t i = s_played % s_n;
    const double prev = s_setpoints[(i + s_n - 1u) % s_n];
    const double next = s_setpoints[(i + 1u) % s_n];
    s_ref_z_m = s_setpoints[i];
    ref_v = (next - prev) * fs * 0.5;
    ref_a = (next - 2.0 * s_ref_z_m + prev) * fs * fs;
    if (s_played >= s_settling_samples) {
      const uint32_t r = s_played - s_settling_samples;
      control_sample* out = &s_ring[r % CONTROL_RING];
      out->z_command_m = s_ref_z_m;
      out->z_measured_m = s.z_m;
      out->x_rad = s.x_rad;
      out->force_n = s.force_n;
      if (r == 0)
        s_start_time_s = (double)s_now_ms / fs;
      s_recorded = r + 1u;
    }
    if (absd(s.z_m - s_ref_z_m) > MAX_TRACKING_ERROR_M) {
      trip(CONTROL_TRIP_TRACKING, MODE_CUT);
    } else if (++s_played == s_total) {
      s_ref_z_m = s_setpoints[0]; /* the periodic trajectory's next setpoint */
      s_mode = MODE_HOLD;
      end_run();
    }
  }
  if (s_mode == MODE_CUT) {
    s_ref_z_m = s.z_m;
    hal_motor(0.0, false);
  } else {
    double u = MOVING_MASS_KG * ref_a + KP * (s_ref_z_m - s.z_m) + KD * (ref_v - v);
    u = u > MAX_FORCE_N ? MAX_FORCE_N : (u < -MAX_FORCE_N ? -MAX_FORCE_N : u);
    hal_motor(u, true);
  }
  ++s_stats.ticks;
  if (hal_tick_wrapped())
    ++s_stats.overruns;
  const uint32_t exit_cycles = hal_tick_cycles();
  const uint32_t cycles = exit_cycles >= entry_cycles
                              ? exit_cycles - entry_cycles
                              : exit_cycles + HAL_TICK_CYCLES - entry_cycles; /* past a wrap */
  if (cycles > s_stats.max_tick_cycles)
    s_stats.max_tick_cycles = cycles;
  if (entry_cycles > s_stats.max_entry_cycles)
    s_stats.max_entry_cycles = entry_cycles;
}

void control_start(const double* setpoints, uint32_t n, uint32_t settling, uint32_t periods) {
  hal_irq_disable();
  s_setpoints = setpoints;
  s_n = n;
  s_settling_samples = n * settling;
  s_total = n * (settling + periods);
  s_played = 0;
  s_recorded = 0;
  s_start_time_s = 0.0;
  s_held_z_m = setpoints[0];
  s_running = true;
  s_last_feed_ms = s_now_ms;
  if (s_mode == MODE_PARK)
    s_play_after_park = true;
  else
    s_mode = MODE_PLAY;
  hal_irq_enable();
}

void control_park(void) {
  hal_irq_disable();
  end_run();
  if (s_mode == MODE_CUT)
    s_ref_z_m = s_last_z_m;
  s_mode = MODE_PARK;
  s_held_z_m = 0.0;
  hal_irq_enable();
}

void control_cut(void) {
  hal_irq_disable();
  end_run();
  s_mode = MODE_CUT;
  s_held_z_m = 0.0; /* as for a trip */
  hal_irq_enable();
}

void control_set_watchdog_ms(uint32_t ms) {
  s_watchdog_ms = ms;
}
void control_feed(void) {
  s_last_feed_ms = s_now_ms;
}
uint32_t control_now_ms(void) {
  return s_now_ms;
}
bool control_running(void) {
  return s_running;
}
uint32_t control_recorded(void) {
  return s_recorded;
}
double control_start_time_s(void) {
  return s_start_time_s;
}
double control_held_z_m(void) {
  return s_held_z_m;
}

bool control_sample_at(uint32_t index, control_sample* out) {
  hal_irq_disable();
  const uint32_t recorded = s_recorded;
  const bool held = index < recorded && recorded - index <= CONTROL_RING;
  if (held)
    *out = s_ring[index % CONTROL_RING];
  hal_irq_enable();
  return held;
}

control_trip control_take_trip(void) {
  hal_irq_disable();
  const control_trip t = s_trip;
  s_trip = CONTROL_TRIP_NONE;
  hal_irq_enable();
  return t;
}

control_stats control_read_stats(void) {
  hal_irq_disable();
  const control_stats s = s_stats;
  hal_irq_enable();
  return s;
}
