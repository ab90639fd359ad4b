// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/similarity/attribute.h"

#include <bit>
#include <cmath>

namespace coopmap::similarity {
namespace {
constexpr int kN = features::kNumFeatureTypes;

/// (x - mean) / |x - mean|, or zeros for a constant vector; and whether it was constant.
std::pair<Eigen::Matrix<float, kN, 1>, bool> normalised(const AttributeVector& x) {
    double mean = 0;
    for (int v : x) mean += v;
    mean /= kN;
    Eigen::Matrix<double, kN, 1> c;
    for (int i = 0; i < kN; ++i) c[i] = x[static_cast<std::size_t>(i)] - mean;
    const double n = c.norm();
    if (n < 1e-12) return {Eigen::Matrix<float, kN, 1>::Zero(), true};
    return {(c / n).cast<float>(), false};
}

unsigned existenceMask(const AttributeVector& x) {
    unsigned m = 0;
    for (int i = 0; i < kN; ++i)
        if (x[static_cast<std::size_t>(i)] > 0) m |= 1u << i;
    return m;
}

double sigmaOf(unsigned ma, unsigned mb) {
    return std::popcount(~(ma ^ mb) & ((1u << kN) - 1)) / static_cast<double>(kN);
}
}  // namespace

double pearson(const AttributeVector& x, const AttributeVector& y) {
    const auto [zx, cx] = normalised(x);
    const auto [zy, cy] = normalised(y);
    if (cx || cy) return (cx && cy && x == y) ? 1.0 : 0.0;
    return static_cast<double>(zx.dot(zy));
}

double existenceAgreement(const AttributeVector& x, const AttributeVector& y) {
    return sigmaOf(existenceMask(x), existenceMask(y));
}

double attributeSimilarity(const AttributeVector& x,
                           const AttributeVector& y,
                           const AttributeParams& p) {
    return p.lambda * pearson(x, y) + p.mu * existenceAgreement(x, y);
}

Eigen::MatrixXf attributeMatrix(std::span<const KeyframeDescriptor> a,
                                std::span<const KeyframeDescriptor> b,
                                const AttributeParams& p) {
    const auto na = static_cast<Eigen::Index>(a.size()), nb = static_cast<Eigen::Index>(b.size());
    Eigen::MatrixXf za(na, kN), zb(nb, kN);
    std::vector<unsigned> ma(a.size()), mb(b.size());
    std::vector<char> ca(a.size()), cb(b.size());
    for (Eigen::Index i = 0; i < na; ++i) {
        const auto [z, c] = normalised(a[static_cast<std::size_t>(i)].G);
        za.row(i) = z.transpose();
        ca[static_cast<std::size_t>(i)] = c;
        ma[static_cast<std::size_t>(i)] = existenceMask(a[static_cast<std::size_t>(i)].G);
    }
    for (Eigen::Index j = 0; j < nb; ++j) {
        const auto [z, c] = normalised(b[static_cast<std::size_t>(j)].G);
        zb.row(j) = z.transpose();
        cb[static_cast<std::size_t>(j)] = c;
        mb[static_cast<std::size_t>(j)] = existenceMask(b[static_cast<std::size_t>(j)].G);
    }
    // rho for all pairs in one product (constant vectors are zero rows: rho = 0, fixed below).
    Eigen::MatrixXf P = static_cast<float>(p.lambda) * (za * zb.transpose());
    const auto mu = static_cast<float>(p.mu), lambda = static_cast<float>(p.lambda);
    for (Eigen::Index j = 0; j < nb; ++j) {
        const auto js = static_cast<std::size_t>(j);
        for (Eigen::Index i = 0; i < na; ++i) {
            const auto is = static_cast<std::size_t>(i);
            P(i, j) += mu * static_cast<float>(sigmaOf(ma[is], mb[js]));
            if (ca[is] && cb[js] && a[is].G == b[js].G) P(i, j) += lambda;
        }
    }
    return P;
}

}  // namespace coopmap::similarity
