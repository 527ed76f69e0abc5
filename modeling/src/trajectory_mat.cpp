// Trajectories as .mat files (trajectory_mat.hpp).
#include "keelson/modeling/trajectory_mat.hpp"

#include "keelson/common/error.hpp"

namespace keelson::modeling {

namespace {

MatValue column(const std::vector<double>& values) {
  return MatValue::matrix(
      Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size())));
}

}  // namespace

MatFile trajectory_to_mat(const Trajectory& tr, const std::vector<Trajectory::Column>& extra) {
  const auto n = static_cast<Eigen::Index>(tr.size());
  MatFile file;
  file.variables.emplace_back("t", column(tr.t));
  for (size_t i = 0; i < tr.state_names.size(); ++i) {
    Eigen::VectorXd v(n);
    for (Eigen::Index k = 0; k < n; ++k)
      v[k] = tr.x[static_cast<size_t>(k)][static_cast<Eigen::Index>(i)];
    file.variables.emplace_back(tr.state_names[i], MatValue::matrix(v));
  }
  for (size_t j = 0; j < tr.input_names.size(); ++j) {
    Eigen::VectorXd v(n);
    for (Eigen::Index k = 0; k < n; ++k)
      v[k] = tr.u[static_cast<size_t>(k)][static_cast<Eigen::Index>(j)];
    file.variables.emplace_back("cmd_" + tr.input_names[j], MatValue::matrix(v));
  }
  for (const Trajectory::Column& c : extra) {
    if (c.values.size() != tr.size())
      throw InputError("trajectory .mat: column '" + c.name + "' has " +
                       std::to_string(c.values.size()) + " values for " +
                       std::to_string(tr.size()) + " samples");
    file.variables.emplace_back(c.name, column(c.values));
  }
  return file;
}

void write_trajectory_mat(const std::string& path, const Trajectory& trajectory,
                          const std::vector<Trajectory::Column>& extra, MatVersion version) {
  write_mat_file(path, trajectory_to_mat(trajectory, extra), version);
}

}  // namespace keelson::modeling
