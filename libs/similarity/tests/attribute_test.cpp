// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/similarity/attribute.h>
#include <gtest/gtest.h>

#include <random>

namespace {
using namespace coopmap::similarity;

TEST(Pearson, MatchesTheTextbookFormula) {
    const AttributeVector x{3, 0, 2, 1, 0, 4}, y{2, 1, 2, 0, 0, 5};
    // E(XY) - E(X)E(Y) over sqrt(E(X^2) - E(X)^2) sqrt(E(Y^2) - E(Y)^2), eq. 14.
    double ex = 0, ey = 0, exy = 0, ex2 = 0, ey2 = 0;
    for (int i = 0; i < 6; ++i) {
        ex += x[i] / 6.0;
        ey += y[i] / 6.0;
        exy += x[i] * y[i] / 6.0;
        ex2 += x[i] * x[i] / 6.0;
        ey2 += y[i] * y[i] / 6.0;
    }
    const double expected = (exy - ex * ey) / std::sqrt(ex2 - ex * ex) / std::sqrt(ey2 - ey * ey);
    EXPECT_NEAR(pearson(x, y), expected, 1e-6);
    EXPECT_NEAR(pearson(x, x), 1.0, 1e-6);
    const AttributeVector neg{0, 3, 1, 2, 3, -1};
    EXPECT_LT(pearson(x, neg), -0.9);
}

TEST(Pearson, ConstantVectorsAreDefined) {
    const AttributeVector zero{}, ones{1, 1, 1, 1, 1, 1}, x{3, 0, 2, 1, 0, 4};
    EXPECT_EQ(pearson(zero, zero), 1.0);  // two empty frames agree
    EXPECT_EQ(pearson(ones, ones), 1.0);
    EXPECT_EQ(pearson(zero, ones), 0.0);  // both constant but different
    EXPECT_EQ(pearson(zero, x), 0.0);
    EXPECT_EQ(pearson(x, ones), 0.0);
}

TEST(ExistenceAgreement, CountsTypesBothHaveOrBothLack) {
    // The paper's scenario-1 reading (METHOD_NOTES C.1): types b and e absent from both count.
    const AttributeVector x{5, 0, 3, 2, 0, 1}, y{4, 0, 2, 1, 0, 0};
    EXPECT_NEAR(existenceAgreement(x, y), 5.0 / 6.0, 1e-9);  // only f differs
    EXPECT_EQ(existenceAgreement(x, x), 1.0);
    EXPECT_EQ(existenceAgreement(AttributeVector{1, 1, 1, 1, 1, 1}, AttributeVector{}), 0.0);
}

TEST(AttributeSimilarity, ReachesThePapersTopScoresForNearIdenticalFrames) {
    // Scenario 1's best pair scored 0.9925: near-identical G with two types absent from both.
    const AttributeVector a{6, 0, 3, 2, 0, 1}, b{6, 0, 3, 2, 0, 1};
    EXPECT_NEAR(attributeSimilarity(a, b, AttributeParams{}), 1.0, 1e-6);
    const AttributeVector c{6, 0, 4, 2, 0, 1};
    const double s = attributeSimilarity(a, c, AttributeParams{});
    EXPECT_GT(s, 0.97);
    EXPECT_LT(s, 1.0);
}

TEST(AttributeMatrix, EqualsThePairwiseFunction) {
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> n(0, 4);
    std::vector<KeyframeDescriptor> a(17), b(23);
    for (auto& d : a)
        for (auto& g : d.G) g = n(rng);
    for (auto& d : b)
        for (auto& g : d.G) g = n(rng) * (n(rng) > 1);
    a[3].G = {};  // constant vectors on both sides
    b[4].G = {};
    b[5].G = {2, 2, 2, 2, 2, 2};
    const AttributeParams p{.lambda = 0.7, .mu = 0.3};
    const auto M = attributeMatrix(a, b, p);
    ASSERT_EQ(M.rows(), 17);
    ASSERT_EQ(M.cols(), 23);
    for (int i = 0; i < 17; ++i)
        for (int j = 0; j < 23; ++j)
            EXPECT_NEAR(M(i, j), attributeSimilarity(a[i].G, b[j].G, p), 1e-5) << i << "," << j;
    EXPECT_NEAR(M(3, 4), 1.0, 1e-6);
}

}  // namespace
