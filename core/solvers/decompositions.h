#pragma once

// Dense Eigen decompositions that several calib files use, compiled once.
//
// Eigen::JacobiSVD<Eigen::MatrixXd> is the costliest Eigen template to compile:
// about 9 s of g++ -O3 (and as much under the sanitizers) in each file that
// instantiates it (homography.cc, zhang.cc, hand_eye.cc, frame_selection.cc).
// Including this header instead of <Eigen/SVD> turns those instantiations into
// calls to the one explicit instantiation in decompositions.cc (an explicit
// instantiation declaration, [temp.explicit]): the same code compiled once, so
// the results are the same bit for bit. A file that does not include it just
// compiles its own copy, as before; fixed-size decompositions (Matrix3d, say)
// are not covered.

#include <Eigen/Core>
#include <Eigen/SVD>

extern template class Eigen::JacobiSVD<Eigen::MatrixXd>;
