// Batches: the single-sample evaluation in a loop over rows of contiguous arrays, split into
// contiguous sample ranges over threads (each with its own workspace), so results are the same
// bits whatever the number of threads.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "internal.hpp"

namespace uwarm {

namespace {

const double* row(const double* base, std::size_t stride, std::size_t k) {
  return base ? base + k * stride : nullptr;
}

std::size_t run_range(const Model& model, Data& data, const BatchInput& in, double* out,
                      std::size_t begin, std::size_t end, DragModel drag) {
  const std::size_t width = model.layout().size();
  std::size_t failed = 0;
  for (std::size_t k = begin; k < end; ++k) {
    SampleInput sample;
    sample.q = row(in.q, in.q_stride, k);
    sample.qd = row(in.qd, in.qd_stride, k);
    sample.current = row(in.current, in.current_stride, k);
    sample.gravity = row(in.gravity, in.gravity_stride, k);
    sample.base_twist = row(in.base_twist, in.base_twist_stride, k);
    sample.base_accel = row(in.base_accel, in.base_accel_stride, k);
    if (!evaluate(model, data, sample, out + k * width, drag)) ++failed;
  }
  return failed;
}

}  // namespace

std::string check_values(const char* name, const double* values, std::size_t count, double bound,
                         const char* unit) {
  for (std::size_t k = 0; k < count; ++k) {
    if (!std::isfinite(values[k])) return std::string(name) + " contains NaN or infinite values";
    if (std::abs(values[k]) > bound) {
      std::ostringstream text;
      text << name << " holds " << values[k] << ", beyond the model's bound of +-" << bound << " "
           << unit << " (no arm operates there)";
      return text.str();
    }
  }
  return "";
}

std::string check_sample(const Model& model, const SampleInput& in, const InputBounds& bounds) {
  const std::size_t n = static_cast<std::size_t>(model.dof());
  const struct {
    const char* name;
    const double* values;
    std::size_t count;
    double bound;
    const char* unit;
  } inputs[] = {{"q", in.q, n, bounds.position, "rad | m"},
                {"qd", in.qd, n, bounds.velocity, "rad/s | m/s"},
                {"current", in.current, 3, bounds.current, "m/s"},
                {"gravity", in.gravity, 3, bounds.gravity, "m/s^2"},
                {"base_twist", in.base_twist, 6, bounds.base_twist, "m/s | rad/s"},
                {"base_accel", in.base_accel, 6, bounds.base_accel, "m/s^2 | rad/s^2"}};
  for (const auto& input : inputs) {
    if (!input.values) continue;
    std::string problem = check_values(input.name, input.values, input.count, input.bound,
                                       input.unit);
    if (!problem.empty()) return problem;
  }
  return "";
}

std::size_t evaluate_batch(const Model& model, std::vector<Data>& workspaces,
                           const BatchInput& input, double* out, int threads,
                           DragModel drag) {
  const std::size_t samples = input.samples;
  const std::size_t parts = std::max<std::size_t>(
      1, std::min<std::size_t>({static_cast<std::size_t>(std::max(threads, 1)), samples,
                                workspaces.size()}));
  if (parts == 1) return run_range(model, workspaces[0], input, out, 0, samples, drag);
  std::vector<std::size_t> failed(parts, 0);
  std::vector<std::thread> pool;
  pool.reserve(parts - 1);
  const std::size_t step = (samples + parts - 1) / parts;
  for (std::size_t p = 1; p < parts; ++p) {
    const std::size_t begin = std::min(samples, p * step), end = std::min(samples, begin + step);
    pool.emplace_back([&, p, begin, end] {
      failed[p] = run_range(model, workspaces[p], input, out, begin, end, drag);
    });
  }
  failed[0] = run_range(model, workspaces[0], input, out, 0, std::min(samples, step), drag);
  for (std::thread& thread : pool) thread.join();
  std::size_t total = 0;
  for (std::size_t f : failed) total += f;
  return total;
}

}  // namespace uwarm
