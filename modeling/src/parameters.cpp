// The fit parameters of a vehicle (parameters.hpp).
#include "keelson/modeling/parameters.hpp"

#include "keelson/modeling/mmg.hpp"

namespace keelson::modeling {

std::vector<std::string> fit_parameter_names(const Vehicle& v) {
  std::vector<std::string> out;
  for (const Coefficient& c : v.coefficients) out.push_back(c.name);
  if (v.mmg)
    for (const char* name : kMmgParameterNames)
      out.push_back(kMmgParameterPrefix + std::string(name));
  return out;
}

std::vector<double> fit_parameter_values(const Vehicle& v) {
  std::vector<double> out;
  for (const Coefficient& c : v.coefficients) out.push_back(c.value);
  if (v.mmg)
    for (double value : mmg_parameter_values(*v.mmg)) out.push_back(value);
  return out;
}

int fit_parameter_index(const Vehicle& v, const std::string& name) {
  const std::vector<std::string> names = fit_parameter_names(v);
  for (size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return static_cast<int>(k);
  return -1;
}

std::string unknown_parameter_message(const Vehicle& v, const std::string& name,
                                      const std::string& what) {
  std::string coefficients, mmg;
  for (const Coefficient& c : v.coefficients)
    coefficients += (coefficients.empty() ? "" : " ") + c.name;
  std::string out = what + " '" + name + "' is not a parameter of " + v.name +
                    " (coefficients: " + (coefficients.empty() ? "none" : coefficients);
  if (v.mmg) {
    out +=
        "; mmg parameters: mmg.R_0 ... mmg.N_rrr, mmg.t_P, mmg.w_P0, mmg.t_R, mmg.a_H, "
        "mmg.x_H_prime, mmg.epsilon, mmg.kappa, mmg.l_R_prime, mmg.gamma_R_minus, "
        "mmg.gamma_R_plus, mmg.f_alpha";
  } else if (name.rfind(kMmgParameterPrefix, 0) == 0) {
    out += "; mmg parameters need an `mmg` section";
  }
  return out + ")";
}

}  // namespace keelson::modeling
