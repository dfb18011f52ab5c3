#pragma once

#include <optional>
#include <string>

namespace ceres {
class LossFunction;
}

namespace calib {

// The robust losses every problem offers. A loss acts on the squared norm
// s = |r|^2 of one whitened residual block; `scale` (a > 0) is where it stops
// being quadratic, in the units of the residual norm (for a whitened residual:
// sigmas). Ceres' definitions (loss_function.h):
// clang-format off
//   none     rho(s) = s
//   huber    rho(s) = s                                for s <= a^2,
//                     2 a sqrt(s) - a^2                otherwise
//   cauchy   rho(s) = a^2 log(1 + s / a^2)
//   soft_l1  rho(s) = 2 a^2 (sqrt(1 + s / a^2) - 1)
//   tukey    rho(s) = a^2 / 3 (1 - (1 - s / a^2)^3)    for s <= a^2,
//                     a^2 / 3                          otherwise
//   arctan   rho(s) = a atan(s / a)
// clang-format on
enum class LossType { kNone, kHuber, kCauchy, kSoftL1, kTukey, kArctan };

// "none", "huber", "cauchy", "soft_l1", "tukey", "arctan"; std::nullopt for
// anything else.
std::optional<LossType> LossTypeFromName(const std::string& name);
std::string LossTypeName(LossType type);
// "none|huber|cauchy|soft_l1|tukey|arctan", for --help texts and error
// messages.
std::string LossTypeNames();

// A new Ceres loss (ownership passes to the caller or the ceres::Problem it is
// given to); nullptr for kNone, which Ceres reads as the plain squared loss.
// CHECK-fails on scale <= 0 for a robust type (validate user input with Check()
// functions first).
ceres::LossFunction* CreateLoss(LossType type, double scale);

// The robust weight rho'(s) of the loss at squared residual norm s: 1 on the
// quadratic part, falling towards 0 for gross outliers (exactly 0 beyond
// tukey's scale). This is the weight iteratively reweighted least squares would
// give the block.
double RobustWeight(LossType type, double scale, double squared_norm);

}  // namespace calib
