// The one leg count of the project: a Stewart platform has six legs. Every
// layer (model, HAL, backends, runtime) takes it from here.
#pragma once

namespace stewart {

inline constexpr int kLegs = 6;

}  // namespace stewart
