/// @file
/// Arduino Uno (ATmega328P) pin map of the AVR port (mcu/ports/avr). Arduino header pin in
/// brackets. Every pin except the ADC spares is used; the map has room for 3 sonars (the reduced
/// configuration wires one, on the sweep servo).
///
/// | function                 | AVR pin       | header          | peripheral                      |
/// |--------------------------|---------------|-----------------|---------------------------------|
/// | sonar trigger 0 / 1 / 2  | PB0/PB2/PB3   | D8 / D10 / D11  | GPIO out                        |
/// | sonar echo 0 / 1 / 2     | PC3/PC4/PC5   | A3 / A4 / A5    | PCINT11..13 (PCINT1 vector)     |
/// | encoder left A / B       | PD2 / PD4     | D2 / D4         | PCINT18 / PCINT20 (PCINT2 vect) |
/// | encoder right A / B      | PD3 / PD7     | D3 / D7         | PCINT19 / PCINT23               |
/// | motor left PWM           | PD6           | D6              | OC0A, Timer0 fast PWM           |
/// | motor right PWM          | PD5           | D5              | OC0B                            |
/// | motor left / right dir   | PB4 / PB5     | D12 / D13       | GPIO out, high = forward        |
/// | sweep servo              | PB1           | D9              | OC1A, Timer1 (also time base)   |
/// | light left / right, ground| PC0/PC1/PC2  | A0 / A1 / A2    | ADC0 / ADC1 / ADC2              |
/// | UART to the bridge       | PD0 / PD1     | D0 RX / D1 TX   | USART0                          |
#pragma once
#include <avr/io.h>

/// Sonars the pin map can wire.
#define HM_PIN_SONAR_MAX 3
#define HM_PIN_TRIG_PORT PORTB
#define HM_PIN_TRIG_DDR DDRB
/// Bit of sonar @p i's trigger in HM_PIN_TRIG_PORT (PB0, PB2, PB3).
#define HM_PIN_TRIG_MASK(i) static_cast<uint8_t>((i) == 0 ? 0x01u : ((i) == 1 ? 0x04u : 0x08u))

#define HM_PIN_ECHO_PIN PINC
#define HM_PIN_ECHO_DDR DDRC
#define HM_PIN_ECHO_PORT PORTC
#define HM_PIN_ECHO_FIRST_BIT 3
#define HM_PIN_ECHO_PCMSK PCMSK1
#define HM_PIN_ECHO_PCIE PCIE1
#define HM_PIN_ECHO_VECT PCINT1_vect

/// Encoders on one pin-change group (0 = pin change, 1 = external interrupts INT0..3).
#define HM_PIN_ENC_EXTINT 0
#define HM_PIN_ENC_PIN PIND
#define HM_PIN_ENC_DDR DDRD
#define HM_PIN_ENC_PORT PORTD
#define HM_PIN_ENC_LA 2
#define HM_PIN_ENC_LB 4
#define HM_PIN_ENC_RA 3
#define HM_PIN_ENC_RB 7
#define HM_PIN_ENC_PCMSK PCMSK2
#define HM_PIN_ENC_PCIE PCIE2
#define HM_PIN_ENC_VECT PCINT2_vect

/// Motor PWM on Timer0 (8-bit fast PWM, clk/8: 7.8 kHz).
#define HM_MOTOR_TIMER4 0
#define HM_PIN_PWM_DDR DDRD
#define HM_PIN_PWM_PORT PORTD
#define HM_PIN_PWM_LEFT_BIT 6
#define HM_PIN_PWM_RIGHT_BIT 5
#define HM_PIN_DIR_DDR DDRB
#define HM_PIN_DIR_PORT PORTB
#define HM_PIN_DIR_LEFT_BIT 4
#define HM_PIN_DIR_RIGHT_BIT 5

/// Servo on OC1A of the time-base Timer1, whose 20 ms period is the servo frame.
#define HM_SERVO_TIMER5 0
#define HM_PIN_SERVO_DDR DDRB
#define HM_PIN_SERVO_BIT 1

/// ADC input (MUX value) of hal::AdcChannel 0, 1, 2.
#define HM_ADC_MUX_LIGHT_LEFT 0
#define HM_ADC_MUX_LIGHT_RIGHT 1
#define HM_ADC_MUX_GROUND 2

#define HM_UART_RX_VECT USART_RX_vect
#define HM_UART_UDRE_VECT USART_UDRE_vect
