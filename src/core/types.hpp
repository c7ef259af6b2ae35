#pragma once
#include <Eigen/Dense>

namespace roeopt {

// Scaled ROE X = a_c [da, dlambda, dex, dey, dix, diy] in metres (model.md sec. 1).
using vec6 = Eigen::Matrix<double, 6, 1>;
using vec3 = Eigen::Vector3d;
using mat6 = Eigen::Matrix<double, 6, 6>;
using mat36 = Eigen::Matrix<double, 3, 6>;
using mat63 = Eigen::Matrix<double, 6, 3>;
using vecx = Eigen::VectorXd;
using matx = Eigen::MatrixXd;

// Index of each ROE component in X.
enum roe_index : int { roe_a = 0, roe_l = 1, roe_ex = 2, roe_ey = 3, roe_ix = 4, roe_iy = 5 };

}  // namespace roeopt
