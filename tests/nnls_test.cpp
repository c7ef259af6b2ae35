// Lawson-Hanson NNLS (solve/nnls.hpp) on problems whose minimiser is known.
#include <catch2/catch.hpp>
#include <random>

#include "solve/nnls.hpp"

using namespace roeopt;

TEST_CASE("NNLS: independent columns keep the positive entries of b and zero the negative", "[unit][nnls]") {
  // A = I: min |a - b| with a >= 0 is the positive part of b.
  vecx b(3);
  b << 3, -2, 1;
  const vecx a = nnls(matx::Identity(3, 3), b);
  REQUIRE(a.size() == 3);
  CHECK(std::abs(a(0) - 3) < 1e-14);
  CHECK(a(1) == 0);
  CHECK(std::abs(a(2) - 1) < 1e-14);
}

TEST_CASE("NNLS: the bound is active where least squares would go negative", "[unit][nnls]") {
  // A = [1 1; 0 1], b = (1, -1): least squares gives a = (2, -1); with a >= 0 the
  // minimiser is a = (1, 0) (residual (0, -1), and A^T r = (0, -1) <= 0 on the bound).
  matx a_mat(2, 2);
  a_mat << 1, 1, 0, 1;
  vecx b(2);
  b << 1, -1;
  const vecx a = nnls(a_mat, b);
  CHECK(std::abs(a(0) - 1) < 1e-14);
  CHECK(a(1) == 0);
  // b = (0, 1): least squares a = (-1, 1); NNLS a = (0, 1/2).
  b << 0, 1;
  const vecx a2 = nnls(a_mat, b);
  CHECK(a2(0) == 0);
  CHECK(std::abs(a2(1) - 0.5) < 1e-14);
}

TEST_CASE("NNLS: random problems satisfy the optimality conditions", "[unit][nnls]") {
  // a >= 0, w = A^T (b - A a) <= 0 where a = 0 and w = 0 where a > 0 (KKT of the
  // convex problem: they characterise its minimiser).
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 50; ++trial) {
    matx a_mat(6, 4);
    vecx b(6);
    for (Eigen::Index i = 0; i < a_mat.size(); ++i) a_mat.data()[i] = normal(rng);
    for (Eigen::Index i = 0; i < b.size(); ++i) b(i) = normal(rng);
    const vecx a = nnls(a_mat, b);
    const vecx w = a_mat.transpose() * (b - a_mat * a);
    int positive = 0;
    for (Eigen::Index j = 0; j < a.size(); ++j) {
      CHECK(a(j) >= 0);
      if (a(j) > 0) {
        ++positive;
        CHECK(std::abs(w(j)) < 1e-12);
      } else {
        CHECK(w(j) < 1e-12);
      }
    }
    // Most draws have an active bound: the test exercises the active set.
    if (trial == 0) CHECK(positive < 4);
  }
}
