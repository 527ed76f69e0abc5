// keelson/modeling/trajectory_mat.hpp: a trajectory as a MATLAB .mat file (`simulate --out
// run.mat`).
//
// One column vector per signal, named as the CSV header names them (simulation.hpp): t [s], the
// states, cmd_<input> for each input, then the extra columns (wave motion, G4 loads), so that
//   >> load run.mat; plot(t, psi)
// works, and the file reads back as identification data (identification/data.hpp: a .mat trial
// run, one variable per column). Written atomically through common/mat_file.hpp.
#pragma once

#include <string>
#include <vector>

#include "keelson/common/mat_file.hpp"
#include "keelson/modeling/simulation.hpp"

namespace keelson::modeling {

// The variables of the file. InputError if an extra column's length is not the number of samples.
MatFile trajectory_to_mat(const Trajectory& trajectory,
                          const std::vector<Trajectory::Column>& extra = {});

// InputError for a name that is not a MATLAB variable name, a refused path or a failed write.
void write_trajectory_mat(const std::string& path, const Trajectory& trajectory,
                          const std::vector<Trajectory::Column>& extra, MatVersion version);

}  // namespace keelson::modeling
