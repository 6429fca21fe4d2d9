#include "mogras/scene/floor_warp.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "mogras/core/error.hpp"

namespace mogras::scene {

namespace {

// smoothstep(t) = 3t^2 - 2t^3 on [0, 1], clamped outside: the ramp of a step rises over
// [d, d + width] along its normal. width 0 is a sharp step at d (height for n.p >= d).
double step_profile(double s, double width) {
  if (width <= 0.0) return s >= 0.0 ? 1.0 : 0.0;
  const double t = std::clamp(s / width, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

double get_number(const nlohmann::json& obj, const char* key, const std::string& file,
                  const std::string& where) {
  const auto it = obj.find(key);
  if (it == obj.end()) throw InputError(file, where, std::string("missing number '") + key + "'");
  if (!it->is_number()) throw InputError(file, where, std::string("'") + key + "' is not a number");
  const double v = it->get<double>();
  if (!std::isfinite(v)) throw InputError(file, where, std::string("'") + key + "' not finite");
  return v;
}

const nlohmann::json& get_array(const nlohmann::json& obj, const char* key,
                                const std::string& file) {
  const auto it = obj.find(key);
  if (it == obj.end() || !it->is_array())
    throw InputError(file, key, std::string("missing array '") + key + "'");
  return *it;
}

}  // namespace

double FloorWarp::height(double x, double y) const {
  double h = offset + slope_x * x + slope_y * y;
  for (const auto& w : waves) h += w.amplitude * std::sin(w.kx * x + w.ky * y + w.phase);
  for (const auto& s : steps) h += s.height * step_profile(s.nx * x + s.ny * y - s.d, s.width);
  return h;
}

bool FloorWarp::is_finite() const {
  bool ok = std::isfinite(offset) && std::isfinite(slope_x) && std::isfinite(slope_y) &&
            std::isfinite(noise_sigma);
  for (const auto& x : waves)
    ok = ok && std::isfinite(x.amplitude) && std::isfinite(x.kx) && std::isfinite(x.ky) &&
         std::isfinite(x.phase);
  for (const auto& x : steps)
    ok = ok && std::isfinite(x.nx) && std::isfinite(x.ny) && std::isfinite(x.d) &&
         std::isfinite(x.height) && std::isfinite(x.width);
  return ok;
}

std::string FloorWarp::to_json() const {
  nlohmann::json j;
  j["format"] = "mogras.floor_warp";
  j["version"] = 1;
  j["offset"] = offset;
  j["slope_x"] = slope_x;
  j["slope_y"] = slope_y;
  j["waves"] = nlohmann::json::array();
  for (const auto& w : waves)
    j["waves"].push_back(
        {{"amplitude", w.amplitude}, {"kx", w.kx}, {"ky", w.ky}, {"phase", w.phase}});
  j["steps"] = nlohmann::json::array();
  for (const auto& s : steps)
    j["steps"].push_back(
        {{"nx", s.nx}, {"ny", s.ny}, {"d", s.d}, {"height", s.height}, {"width", s.width}});
  j["noise_sigma"] = noise_sigma;
  return j.dump(1) + "\n";
}

FloorWarp FloorWarp::from_json(const std::string& text, const std::string& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(file, "byte " + std::to_string(e.byte),
                     std::string("malformed JSON: ") + e.what());
  } catch (const nlohmann::json::exception& e) {  // e.g. a number such as 1e400 overflows
    throw InputError(file, "", std::string("malformed JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError(file, "top level", "expected a JSON object");
  if (const auto it = j.find("version"); it != j.end() && !(it->is_number_integer() && *it == 1))
    throw InputError(file, "version", "unsupported floor warp version (expected 1)");
  FloorWarp w;
  w.offset = get_number(j, "offset", file, "top level");
  w.slope_x = get_number(j, "slope_x", file, "top level");
  w.slope_y = get_number(j, "slope_y", file, "top level");
  w.noise_sigma = get_number(j, "noise_sigma", file, "top level");
  if (w.noise_sigma < 0) throw InputError(file, "noise_sigma", "must be >= 0");
  const auto& waves = get_array(j, "waves", file);
  for (std::size_t i = 0; i < waves.size(); ++i) {
    const std::string where = "waves[" + std::to_string(i) + "]";
    if (!waves[i].is_object()) throw InputError(file, where, "expected an object");
    w.waves.push_back(
        {get_number(waves[i], "amplitude", file, where), get_number(waves[i], "kx", file, where),
         get_number(waves[i], "ky", file, where), get_number(waves[i], "phase", file, where)});
  }
  const auto& steps = get_array(j, "steps", file);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const std::string where = "steps[" + std::to_string(i) + "]";
    if (!steps[i].is_object()) throw InputError(file, where, "expected an object");
    Step s{get_number(steps[i], "nx", file, where), get_number(steps[i], "ny", file, where),
           get_number(steps[i], "d", file, where), get_number(steps[i], "height", file, where),
           get_number(steps[i], "width", file, where)};
    if (s.width < 0) throw InputError(file, where, "width must be >= 0");
    w.steps.push_back(s);
  }
  return w;
}

}  // namespace mogras::scene
