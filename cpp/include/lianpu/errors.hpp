// Errors raised by the core for bad user input.
//
// The core never crashes on bad input: it throws InputError with a message that names the
// argument, what was expected and what came. The bindings turn it into
// lianpu.errors.InputError (a ValueError).
#pragma once

#include <stdexcept>
#include <string>

namespace lianpu {

class InputError : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

// Throws InputError("<argument>: <message>").
[[noreturn]] inline void fail(const std::string& argument, const std::string& message) {
    throw InputError(argument + ": " + message);
}

}  // namespace lianpu
