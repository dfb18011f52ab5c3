#include "core/solvers/decompositions.h"

// The explicit instantiation definitions that decompositions.h declares.
template class Eigen::JacobiSVD<Eigen::MatrixXd>;
