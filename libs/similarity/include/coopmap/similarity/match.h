// SPDX-License-Identifier: BSD-3-Clause
// The three-stage funnel of paper Sec. III-C: attribute, topology (direction + distribution), ICP.
#pragma once

#include <coopmap/similarity/attribute.h>
#include <coopmap/similarity/topology.h>

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <optional>

namespace coopmap::similarity {

/// All parameters of the funnel.
struct MatchParams {
    AttributeParams attribute;
    TopologyParams topology;
    IcpEvalParams icp;
};

/// A frame pair that reached the ICP stage.
struct Candidate {
    int a = 0, b = 0;  ///< positions in the A and B descriptor sequences
    double p_av = 0;   ///< attribute similarity
    DistributionScore distribution;
    double icp_score = 0;         ///< [m^2] two-way truncated mean squared distance (IcpEvalParams)
    double matched_fraction = 0;  ///< the smaller share of either cloud matched within the gate
    /// [m^2] the same score on the submap pair (NaN: not checked, e.g. the keyframes' own score
    /// already rejects the pair). A candidate is accepted only if this is under accept_score
    /// too; T_a_b is then the submap alignment.
    double submap_score = std::numeric_limits<double>::quiet_NaN();
    /// freeSpaceConflict of the robots' context around the pair with this transform (NaN: not
    /// checked); over IcpEvalParams::max_conflict the candidate is rejected (the value is then
    /// a lower bound: the second direction is not computed, ConflictCheck).
    double context_conflict = std::numeric_limits<double>::quiet_NaN();
    /// Smallest translational constraint of the alignment T_a_b comes from (the submap's when
    /// checked, else the keyframes'): the effective number of points facing the least
    /// constrained direction (Icp2DResult::min_constraint). Near 0 in a corridor: the transform
    /// can slide along it, and any corridor fits any other.
    double min_constraint = 0;
    int icp_quarter_turns = 0;  ///< the orientation hypothesis the best ICP started from
    bool accepted = false;      ///< score < accept_score and enough points matched
    /// Rejected by the ambiguity test (IcpEvalParams::ambiguity_ratio): another accepted
    /// candidate of a comparable score implies a different map-to-map transform.
    bool ambiguous = false;
    mrpt::poses::CPose2D T_a_b;  ///< B's (levelled) sensor frame in A's, after ICP
};

/// Pairs left after each stage (Table 10).
struct Funnel {
    std::size_t pairs = 0, attribute = 0, direction = 0, distribution = 0, icp = 0;
};

/// Seconds spent in each stage.
struct StageTiming {
    double attribute = 0, topology = 0, icp = 0;
    /// The parts of icp: the keyframe pairs' ICP and score, the submap check, the verification.
    double icp_keyframes = 0, icp_submaps = 0, icp_verification = 0;
    StageTiming& operator+=(const StageTiming& o) {
        attribute += o.attribute;
        topology += o.topology;
        icp += o.icp;
        icp_keyframes += o.icp_keyframes;
        icp_submaps += o.icp_submaps;
        icp_verification += o.icp_verification;
        return *this;
    }
};

/// How far a pair got through the funnel.
enum class Stage : std::uint8_t {
    Excluded = 0,             ///< a keyframe with too few features
    DroppedAttribute = 1,     ///< not in the top keep_fraction by P_av
    DroppedDirection = 2,     ///< different relation kinds
    DroppedDistribution = 3,  ///< not among the keep_best by P_dv
    RejectedIcp = 4,  ///< ICP score over accept_score, too little matched, or free-space conflict
    Accepted = 5,     ///< an accepted overlap candidate
};

/// Outcome of matchKeyframes. No accepted pair (no overlap) is an expected outcome: best is empty.
struct MatchResult {
    Funnel funnel;
    StageTiming timing;
    Eigen::MatrixXf P_av;  ///< rows A, columns B
    /// P_dv of every pair when asked for (full_distribution), else of the direction survivors
    /// only (NaN elsewhere).
    Eigen::MatrixXf P_dv;
    /// The stage each pair reached (a Stage value), rows A, columns B.
    Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic> stage;
    /// The ICP stage's pairs: the accepted ones first, each group by score (lowest first).
    std::vector<Candidate> candidates;
    std::optional<Candidate> best;
    /// The ICP stage went beyond keep_best (Widening) and evaluated this many pairs; 0: not.
    int widened_to = 0;
};

/// Beyond the paper: the ICP stage continued down the P_dv ranking when the keep_best pairs hold
/// no overlap the caller trusts. Repeated structure (a garage's bays) can keep the true pairs
/// just out of the first keep_best. The stage then evaluates twice as many pairs at a time
/// (2, 4, 8 ... times keep_best, at most max_pairs) until `enough` holds for the result so far;
/// the candidates already evaluated are not evaluated again. Once widened every candidate is
/// judged by accept_score x score_share (more hypotheses, a stricter score). When no widened
/// step yields a best pair, the result is the paper's stage's.
struct Widening {
    int max_pairs = 0;         ///< pairs evaluated in all at most; <= keep_best: off
    double score_share = 0.5;  ///< accept_score scale once widened
    /// Whether a result needs no more pairs (e.g. an accepted candidate the merge would take).
    std::function<bool(const MatchResult&)> enough;
};

/// Runs the funnel over all A x B keyframe pairs.
/// With `widening`, the ICP stage is widened as described there when `widening->enough` is false
/// for the paper's stage.
[[nodiscard]] MatchResult matchKeyframes(std::span<const KeyframeDescriptor> a,
                                         std::span<const KeyframeDescriptor> b,
                                         const MatchParams& params,
                                         bool full_distribution = false,
                                         const Widening* widening = nullptr);

/// Moves `best` (a candidate with its T_a_b) to the overlap: the keyframe pair that comes closest
/// under the map-to-map transform it implies, facing within IcpEvalParams::overlap_heading; the
/// best-scoring pair can be metres from it (a partial view). T_a_b, icp_score and
/// matched_fraction are those of the new pair. Needs keyframe poses (else unchanged).
void recentreBest(Candidate& best,
                  std::span<const KeyframeDescriptor> a,
                  std::span<const KeyframeDescriptor> b,
                  const IcpEvalParams& params);

/// The ambiguity test (IcpEvalParams::ambiguity_ratio; beyond the paper): every accepted
/// candidate for which another accepted candidate with a score under ambiguity_ratio times its
/// own implies a different map-to-map transform is marked ambiguous and no longer accepted.
/// Candidates whose keyframes have no map pose are left as they are. matchKeyframes applies it
/// after judging each ICP stage's candidates.
void rejectAmbiguous(std::vector<Candidate>& candidates,
                     std::span<const KeyframeDescriptor> a,
                     std::span<const KeyframeDescriptor> b,
                     const IcpEvalParams& params);

/// The initial guess of T_a_b implied by a distribution match: B's canonical frame rotated by
/// `quarter_turns` x 90 deg about the square's centre and shifted by (shift_row, shift_col)
/// cells lands on A's canonical frame.
[[nodiscard]] mrpt::poses::CPose2D hypothesis(const KeyframeDescriptor& a,
                                              const KeyframeDescriptor& b,
                                              int quarter_turns,
                                              int shift_row,
                                              int shift_col);

}  // namespace coopmap::similarity
