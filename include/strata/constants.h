#pragma once

namespace strata {
inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kInvPi = 1.0 / kPi;
inline constexpr double kInv4Pi = 1.0 / (4.0 * kPi);
inline constexpr double kTwoPi = 2.0 * kPi;
}  // namespace strata
