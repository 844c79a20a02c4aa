// SPDX-License-Identifier: MIT
// Depth resolution, measured: the width of the depth-code step around an eye depth w, for Fixel's code and, for
// comparison, the standard 16-bit z/w mapping.
#pragma once

namespace fixel::host {

// Smallest and largest w giving the same Fixel depth code as w (s = near/w rounded to Q1.31, as the pipeline
// rounds it), found by bisection; the difference is the resolution at w.
double fixel_depth_step(double near, double far, double w);

// The same for a 16-bit buffer holding round(65535 · (z/w + 1)/2) of glm::perspective's z/w.
double standard_depth_step(double near, double far, double w);

}  // namespace fixel::host
