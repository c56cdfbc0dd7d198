/* wpg rig firmware: the rig's side of docs/protocol.md on an LM3S6965 (docs/firmware.md). */
#include "hal.h"
#include "rig.h"

int main(void) {
  hal_init();
  hal_console_write("wpg-fw: rig protocol version 2, 1 kHz loop\n");
  for (;;) {
    uint8_t byte;
    while (hal_link_getc(&byte))
      rig_receive(byte);
    rig_poll();
    hal_wait_for_interrupt(); /* the next byte or tick */
  }
}
