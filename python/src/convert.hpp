// python/src/convert.hpp: the conversions the binding files share: a numpy array from the
// libraries' sequences of matrices (frequency and time responses), and a trajectory as columns.
#pragma once

#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <Eigen/Dense>

#include "keelson/modeling/simulation.hpp"

namespace keelson::python {

// A sequence of equally sized matrices as one array of shape (k, rows, cols).
template <typename Scalar>
pybind11::array_t<Scalar> stack(const std::vector<Eigen::Matrix<Scalar, -1, -1>>& ms,
                                Eigen::Index rows, Eigen::Index cols) {
  pybind11::array_t<Scalar> out({static_cast<pybind11::ssize_t>(ms.size()),
                                 static_cast<pybind11::ssize_t>(rows),
                                 static_cast<pybind11::ssize_t>(cols)});
  auto view = out.template mutable_unchecked<3>();
  for (std::size_t k = 0; k < ms.size(); ++k)
    for (Eigen::Index i = 0; i < rows; ++i)
      for (Eigen::Index j = 0; j < cols; ++j)
        view(static_cast<pybind11::ssize_t>(k), i, j) = ms[k](i, j);
  return out;
}

// The trajectory as the columns of `keelson simulate --out`: "t", the states, "cmd_<input>", each
// a 1-D array (vehicle.cpp).
pybind11::dict columns(const modeling::Trajectory& tr);

}  // namespace keelson::python
