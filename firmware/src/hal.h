/* The hardware-abstraction layer. hal_mcu.c drives the parts of the LM3S6965 that QEMU's
 * lm3s6965evb emulates as well as the real chip (clock, SysTick, UART0 to the host, UART1 for
 * the console); the plant side has two implementations: plant_sim.c, a fixed-step model of the
 * heave drive and plate run inside the tick, and plant_board.c, the real peripherals (PWM to the
 * motor drive, QEI on the two encoders, ADC on the load cell; pin map in docs/firmware.md). */
#ifndef WPG_FW_HAL_H
#define WPG_FW_HAL_H

#include <stdbool.h>
#include <stdint.h>

#define HAL_CPU_HZ 50000000u /* 200 MHz PLL / 4 */
#define HAL_TICK_HZ 1000u
#define HAL_TICK_CYCLES (HAL_CPU_HZ / HAL_TICK_HZ)

/* Clock, UARTs and the plant; then starts the 1 kHz SysTick, whose handler calls
 * control_tick(). */
void hal_init(void);

/* The host link, UART0. Bytes received are queued by the UART interrupt. */
bool hal_link_getc(uint8_t* byte);
/* Count of bytes the receive queue dropped because it was full. */
uint32_t hal_link_overflows(void);
void hal_link_write(const uint8_t* bytes, uint32_t n);

/* The console, UART1: telemetry lines, outside the protocol. */
void hal_console_write(const char* text);

/* CPU cycles since the current tick's SysTick wrap (SysTick counts the CPU clock); and whether
 * another wrap came since the tick began (it overran its 1 ms). */
uint32_t hal_tick_cycles(void);
bool hal_tick_wrapped(void);

/* The stack's size, and the most of it used since start (its painted words overwritten). */
uint32_t hal_stack_size_bytes(void);
uint32_t hal_stack_peak_bytes(void);

void hal_irq_disable(void);
void hal_irq_enable(void);
void hal_wait_for_interrupt(void);

/* The plant. */
typedef struct {
  double z_m;     /* heave, from the motor encoder through the yoke */
  double x_rad;   /* plate rotation, from its encoder */
  double force_n; /* heave force on the load cell */
} hal_sensors;
void hal_plant_init(void);
/* Reads the sensors at the tick (the simulated plant first advances one tick). */
void hal_plant_read(hal_sensors* out);
/* Sets the drive's force command [N], held until the next tick; `enabled` false cuts the drive
 * (and on the board, engages the brake). */
void hal_motor(double force_n, bool enabled);

#endif
