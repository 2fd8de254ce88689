# cmake -DIN=file -DOUT=file.cpp -P embed.cmake: writes the bytes of IN as a flash array.
file(READ ${IN} _hex HEX)
string(LENGTH "${_hex}" _n)
math(EXPR _bytes "${_n} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," _arr "${_hex}")
file(WRITE ${OUT} "// Generated from ${IN} by mcu/bench/embed.cmake.\n#include <avr/pgmspace.h>\n#include <stdint.h>\n#include <stddef.h>\nextern const uint8_t kGoldenTrace[] PROGMEM;\nextern const size_t kGoldenTraceLen;\nconst uint8_t kGoldenTrace[] PROGMEM = {${_arr}};\nconst size_t kGoldenTraceLen = ${_bytes};\n")
