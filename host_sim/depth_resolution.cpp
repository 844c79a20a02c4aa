// SPDX-License-Identifier: MIT
// fixel-sim depth-resolution: the depth figures docs/pipeline.md states, measured from the real depth code.
#include "depth_resolution.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <functional>

#include "commands.h"
#include "fixel/depth.h"
#include "scene_setup.h"

namespace fixel::host {

namespace {

// Width of the run of w around `w` over which code(w) is constant.
double bucket_width(double w, const std::function<long(double)>& code) {
  const long c = code(w);
  auto edge = [&](double direction) {
    double inside = 0, outside = w;  // distance from w: `inside` keeps the code, `outside` changes it
    while (code(w + direction * outside) == c && outside < 1e9) outside *= 2;
    for (int i = 0; i < 80; ++i) {
      const double mid = (inside + outside) / 2;
      (code(w + direction * mid) == c ? inside : outside) = mid;
    }
    return inside;
  };
  return edge(+1) + edge(-1);
}

}  // namespace

double fixel_depth_step(double near, double far, double w) {
  const DepthParams d = make_depth_params(platform::to_q16(near), platform::to_q16(far));
  return bucket_width(w, [&](double x) {
    const double s = std::round(2147483648.0 * near / x);
    if (s < d.s_far) return long(depth_clear);
    return long(depth_code(d, static_cast<uint32_t>(std::min(s, 2147483648.0))));
  });
}

double standard_depth_step(double near, double far, double w) {
  return bucket_width(w, [&](double x) {
    if (x > far) return -1L;  // clipped: a code of its own
    const double z_ndc = (far + near) / (far - near) - 2 * far * near / ((far - near) * x);  // z/w of glm::perspective
    return std::lround(65535.0 * (std::clamp(z_ndc, -1.0, 1.0) + 1) / 2);
  });
}

void add_depth_resolution_command(CLI::App& app) {
  struct Options {
    double near = 0.1, far = 100;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("depth-resolution", "Measure the z-buffer's depth resolution from near to far");
  cmd->add_option("--near", o->near, "Near plane distance (default 0.1)")->check(CLI::PositiveNumber);
  cmd->add_option("--far", o->far, "Far plane distance (default 100)")->check(CLI::PositiveNumber);
  cmd->callback([o] {
    if (!(o->far > o->near)) throw CLI::ValidationError("--far", "must be greater than --near");
    const DepthParams d = make_depth_params(platform::to_q16(o->near), platform::to_q16(o->far));
    std::printf("near %g, far %g: Fixel depth code with a %d-bit mantissa\n", o->near, o->far, d.mantissa_bits);
    std::printf("%-8s %12s %16s %16s\n", "where", "w", "Fixel step", "z/w 16-bit step");
    const struct {
      const char* name;
      double w;
    } points[] = {{"near", o->near * 1.0001}, {"middle", (o->near + o->far) / 2}, {"far", o->far * 0.9999}};
    for (const auto& p : points)
      std::printf("%-8s %12g %16.3g %16.3g\n", p.name, p.w, fixel_depth_step(o->near, o->far, p.w),
                  standard_depth_step(o->near, o->far, p.w));
  });
}

}  // namespace fixel::host
