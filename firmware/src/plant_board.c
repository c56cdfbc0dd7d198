/* The plant side of the HAL on the real board (docs/firmware.md, "A real board"): the heave
 * motor's servo amplifier in torque mode commanded by PWM2 (PB0, 20 kHz, 50 % = no force) and
 * enabled by PD5; the crank encoder on QEI0 (PhA0 PC4, PhB0 PC6), the heave z = r sin(angle) of
 * the scotch yoke; the plate's encoder on QEI1 (PhA1 PE3, PhB1 PE2); the load cell's amplifier
 * on ADC0. */
#include "hal.h"
#include "lm3s6965.h"

#define PWM_PERIOD (HAL_CPU_HZ / 20000u) /* 2500 counts */
#define MAX_FORCE_N 400.0                /* amplifier's full scale */
#define CRANK_RADIUS_M 0.05
#define CRANK_COUNTS 4000.0 /* 1000 lines, both edges of both phases */
#define PLATE_COUNTS 8000.0
#define LOAD_CELL_N_PER_COUNT 0.05 /* amplifier and 10-bit ADC, calibrated on the rig */
#define LOAD_CELL_ZERO_COUNTS 512.0
#define PI 3.14159265358979323846
#define ENABLE_PIN 0x20u /* PD5 */

static int32_t s_adc_last;

void hal_plant_init(void) {
  SYSCTL_RCGC0 |= RCGC0_PWM | RCGC0_ADC;
  SYSCTL_RCGC1 |= RCGC1_QEI0 | RCGC1_QEI1;
  GPIO_AFSEL(GPIO_B) |= 0x01u; /* PB0 PWM2 */
  GPIO_DEN(GPIO_B) |= 0x01u;
  GPIO_AFSEL(GPIO_C) |= 0x50u; /* PC4 PhA0, PC6 PhB0 */
  GPIO_DEN(GPIO_C) |= 0x50u;
  GPIO_AFSEL(GPIO_E) |= 0x0Cu; /* PE2 PhB1, PE3 PhA1 */
  GPIO_DEN(GPIO_E) |= 0x0Cu;
  GPIO_DIR(GPIO_D) |= ENABLE_PIN;
  GPIO_DEN(GPIO_D) |= ENABLE_PIN;
  GPIO_DATA(GPIO_D, ENABLE_PIN) = 0;
  PWM1_CTL = 0;
  PWM1_LOAD = PWM_PERIOD - 1u;
  PWM1_CMPA = PWM_PERIOD / 2u;
  PWM1_GENA = 0x8Cu; /* high at load, low at compare A going down */
  PWM1_CTL = 1u;
  PWM_ENABLE = 1u << 2;
  QEI_MAXPOS(QEI0) = 0xFFFFFFFFu;
  QEI_MAXPOS(QEI1) = 0xFFFFFFFFu;
  QEI_CTL(QEI0) = QEI_CTL_ENABLE_CAPMODE_AB;
  QEI_CTL(QEI1) = QEI_CTL_ENABLE_CAPMODE_AB;
  ADC_ACTSS = 0;
  ADC_SSMUX3 = 0;    /* ADC0 */
  ADC_SSCTL3 = 0x6u; /* end of sequence, raise the flag */
  ADC_ACTSS = 1u << 3;
  ADC_PSSI = 1u << 3;
}

/* sin(a) for |a| <= pi: odd Taylor terms to a^11, error below 1e-8 on that range. */
static double sine(double a) {
  const double a2 = a * a;
  double term = a, sum = a;
  for (int k = 1; k <= 5; ++k) {
    term *= -a2 / (double)((2 * k) * (2 * k + 1));
    sum += term;
  }
  return sum;
}

void hal_plant_read(hal_sensors* out) {
  const int32_t crank = (int32_t)QEI_POS(QEI0);
  const int32_t plate = (int32_t)QEI_POS(QEI1);
  if ((ADC_RIS & (1u << 3)) != 0) { /* the conversion started at the last tick */
    s_adc_last = (int32_t)(ADC_SSFIFO3 & 0x3FFu);
    ADC_ISC = 1u << 3;
  }
  ADC_PSSI = 1u << 3;
  const double turns = (double)(crank % (int32_t)CRANK_COUNTS) / CRANK_COUNTS;
  double angle = 2.0 * PI * turns;
  if (angle > PI)
    angle -= 2.0 * PI;
  else if (angle < -PI)
    angle += 2.0 * PI;
  out->z_m = CRANK_RADIUS_M * sine(angle);
  out->x_rad = 2.0 * PI * (double)plate / PLATE_COUNTS;
  out->force_n = ((double)s_adc_last - LOAD_CELL_ZERO_COUNTS) * LOAD_CELL_N_PER_COUNT;
}

void hal_motor(double force_n, bool enabled) {
  double duty = 0.5 + 0.5 * force_n / MAX_FORCE_N;
  duty = duty < 0.02 ? 0.02 : (duty > 0.98 ? 0.98 : duty);
  PWM1_CMPA = (uint32_t)(duty * (double)PWM_PERIOD);
  GPIO_DATA(GPIO_D, ENABLE_PIN) = enabled ? ENABLE_PIN : 0u;
}
