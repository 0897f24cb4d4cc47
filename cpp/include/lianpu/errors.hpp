// Errors raised by the core for bad user input.
//
// The core never crashes on bad input: it throws InputError with a message that names the
// argument, what was expected and what came. The bindings turn it into
// lianpu.errors.InputError (a ValueError).
#pragma once

#include <charconv>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace lianpu {

// v as Python's repr writes it: the fewest digits that read back as v ("1e-06", "0.25",
// "100.0", "nan"), so that a message never shows two different numbers alike.
inline std::string repr(double v) {
    if (v != v) return "nan";  // not "-nan" for a NaN with its sign bit set
    char buf[32];
    // Shortest round trip, as d.ddde+XX.
    const auto end = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific).ptr;
    std::string s(buf, end);
    const auto e = s.find('e');
    if (e == std::string::npos) return s;  // inf, -inf
    const std::string sign = s[0] == '-' ? "-" : "";
    std::string digits = s.substr(sign.size(), e - sign.size());
    if (digits.size() > 1) digits.erase(1, 1);           // the point
    const int point = std::atoi(s.c_str() + e + 1) + 1;  // digits before the decimal point
    // Python's rule: positional from 1e-4 to below 1e16, else scientific.
    if (point > 16 || point < -3) return s;
    const int n = static_cast<int>(digits.size());
    if (point <= 0) return sign + "0." + std::string(-point, '0') + digits;
    if (point >= n) return sign + digits + std::string(point - n, '0') + ".0";
    return sign + digits.substr(0, point) + "." + digits.substr(point);
}

class InputError : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

// Throws InputError("<argument>: <message>").
[[noreturn]] inline void fail(const std::string& argument, const std::string& message) {
    throw InputError(argument + ": " + message);
}

}  // namespace lianpu
