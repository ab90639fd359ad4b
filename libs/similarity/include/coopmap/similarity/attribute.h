// SPDX-License-Identifier: BSD-3-Clause
// Attribute similarity P_av (paper eq. 14-16).
#pragma once

#include <coopmap/similarity/descriptor.h>
#include <coopmap/similarity/params.h>

#include <Eigen/Core>

namespace coopmap::similarity {

using AttributeVector = std::array<int, features::kNumFeatureTypes>;

/// Pearson's correlation of two attribute vectors (eq. 14). Undefined in the paper when a vector
/// is constant (zero variance); defined here as 1 when both are constant and equal, else 0.
[[nodiscard]] double pearson(const AttributeVector& x, const AttributeVector& y);

/// sigma (eq. 15): the share of the six types on which both frames agree about existence (both
/// have the type, or both lack it) — the reading of METHOD_NOTES C.1.
[[nodiscard]] double existenceAgreement(const AttributeVector& x, const AttributeVector& y);

/// P_av = lambda * rho + mu * sigma (eq. 16).
[[nodiscard]] double attributeSimilarity(const AttributeVector& x,
                                         const AttributeVector& y,
                                         const AttributeParams& p);

/// P_av of every pair, rows robot A, columns robot B; the same values as attributeSimilarity,
/// computed as one matrix product over precomputed normalised vectors.
[[nodiscard]] Eigen::MatrixXf attributeMatrix(std::span<const KeyframeDescriptor> a,
                                              std::span<const KeyframeDescriptor> b,
                                              const AttributeParams& p);

}  // namespace coopmap::similarity
