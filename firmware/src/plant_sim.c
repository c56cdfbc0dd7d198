/* The simulated plant behind the HAL: a fixed-step model of the heave drive and the plate, run
 * inside the tick (4 semi-implicit Euler steps of 0.25 ms). The point is the protocol and the
 * timing, not the fluid: the heave is a moving mass with viscous and quadratic drag, the plate's
 * rotation is driven by a thrust that grows with the heave speed squared against a quadratic
 * drag, and the load cell sees the plate's inertia, weight and heave drag. */
#include "hal.h"

#define SUBSTEPS 4
#define MOVING_MASS_KG 2.0  /* motor, yoke and plate, reflected to the heave */
#define PLATE_MASS_KG 0.515 /* on the load cell */
#define GRAVITY_M_S2 9.80665
#define HEAVE_VISCOUS_N_S_M 4.0 /* drive friction */
#define HEAVE_DRAG_N_S2_M2 6.0  /* fluid on the heaving plate */
#define THRUST_N_M_S2_M2 0.5    /* forward torque per (heave speed)^2 */
#define SPIN_DRAG_N_M_S2 0.1    /* rotational drag */
#define INERTIA_KG_M2 0.02

static double s_z, s_v, s_x, s_w, s_force, s_accel;
static bool s_enabled;

void hal_plant_init(void) {}

void hal_motor(double force_n, bool enabled) {
  s_force = force_n;
  s_enabled = enabled;
}

void hal_plant_read(hal_sensors* out) {
  const double h = 1.0 / (double)(HAL_TICK_HZ * SUBSTEPS);
  const double drive = s_enabled ? s_force : 0.0;
  for (int k = 0; k < SUBSTEPS; ++k) {
    const double drag = HEAVE_DRAG_N_S2_M2 * s_v * (s_v < 0.0 ? -s_v : s_v);
    s_accel = (drive - HEAVE_VISCOUS_N_S_M * s_v - drag) / MOVING_MASS_KG;
    s_v += h * s_accel;
    s_z += h * s_v;
    const double spin =
        THRUST_N_M_S2_M2 * s_v * s_v - SPIN_DRAG_N_M_S2 * s_w * (s_w < 0.0 ? -s_w : s_w);
    s_w += h * spin / INERTIA_KG_M2;
    s_x += h * s_w;
  }
  out->z_m = s_z;
  out->x_rad = s_x;
  out->force_n = PLATE_MASS_KG * (s_accel + GRAVITY_M_S2) +
                 HEAVE_DRAG_N_S2_M2 * s_v * (s_v < 0.0 ? -s_v : s_v);
}
