// SPDX-License-Identifier: GPL-3.0-or-later
// Error handling in the spirit of deal.II: a thrown InputError for anything a
// user can get wrong (bad numbers in a dictionary, an unsupported laminate),
// an assertion for programmer errors (an index out of range, a broken
// invariant) that must never be reachable from input.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

namespace snapfoam::shell {

/// A problem with what the user asked for; the message names the culprit.
class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A numerical method did not converge; never turned into a silent number.
class ConvergenceError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Throws InputError unless value is finite.
inline void requireFinite(double value, const std::string& name)
{
    if (!std::isfinite(value))
        throw InputError(name + " must be a finite number, got " + std::to_string(value));
}

/// Throws InputError unless value is finite and strictly positive.
inline void requirePositive(double value, const std::string& name)
{
    requireFinite(value, name);
    if (!(value > 0.0))
        throw InputError(name + " must be positive, got " + std::to_string(value));
}

}  // namespace snapfoam::shell

/// Programmer-error check, active in every build type (cheap, and a wrong
/// index in a numerical kernel is worse than a few nanoseconds).
#define SNAPFOAM_ASSERT(condition, message)                                          \
    do {                                                                             \
        if (!(condition))                                                            \
            throw std::logic_error(std::string("snapfoam internal error: ") + message \
                                   + " (" #condition ") at " __FILE__ ":"            \
                                   + std::to_string(__LINE__));                      \
    } while (false)
