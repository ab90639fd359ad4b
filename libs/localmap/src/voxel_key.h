// SPDX-License-Identifier: BSD-3-Clause
// A 64-bit key of the voxel holding a point (private to localmap).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace coopmap::localmap::detail {

/// The voxel of p for voxels of size 1 / inv: 21 bits per axis (+-2^20 voxels).
inline std::uint64_t voxelKey(const Eigen::Vector3f& p, float inv) {
    const auto q = [inv](float v) {
        return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inv)) +
                                          (1 << 20)) &
               0x1FFFFF;
    };
    return (q(p.x()) << 42) | (q(p.y()) << 21) | q(p.z());
}

/// Voxel key -> dense index (0, 1, 2, ... in first-seen order), open addressing with linear
/// probing: two flat arrays, where std::unordered_map allocated a node per voxel (a turn's f_p
/// thins to about 4k voxels).
class VoxelIndex {
public:
    /// Room for `expected` keys without rehashing.
    explicit VoxelIndex(std::size_t expected) {
        std::size_t cap = 16;
        while (cap < 2 * expected) cap *= 2;
        reset(cap);
    }
    /// The index of `key`, and whether it was new (then index == the previous size()).
    std::pair<std::uint32_t, bool> insert(std::uint64_t key) {
        if (2 * (size_ + 1) > keys_.size()) grow();
        const std::size_t i = find(key);
        if (keys_[i] == key) return {values_[i], false};
        keys_[i] = key;
        values_[i] = static_cast<std::uint32_t>(size_);
        return {static_cast<std::uint32_t>(size_++), true};
    }
    [[nodiscard]] std::size_t size() const { return size_; }

private:
    static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // voxelKey uses 63 bits
    std::vector<std::uint64_t> keys_;
    std::vector<std::uint32_t> values_;
    std::size_t mask_ = 0, size_ = 0;
    int shift_ = 0;

    /// The slot holding `key`, or the empty one where it would go (linear probing from its
    /// Fibonacci hash).
    [[nodiscard]] std::size_t find(std::uint64_t key) const {
        auto i = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
        while (keys_[i] != kEmpty && keys_[i] != key) i = (i + 1) & mask_;
        return i;
    }
    void reset(std::size_t cap) {
        keys_.assign(cap, kEmpty);
        values_.assign(cap, 0);
        mask_ = cap - 1;
        shift_ = 64;
        for (std::size_t c = cap; c > 1; c /= 2) --shift_;
    }
    void grow() {
        std::vector<std::uint64_t> keys = std::move(keys_);
        std::vector<std::uint32_t> values = std::move(values_);
        reset(2 * keys.size());
        for (std::size_t j = 0; j < keys.size(); ++j) {
            if (keys[j] == kEmpty) continue;
            const std::size_t i = find(keys[j]);
            keys_[i] = keys[j];
            values_[i] = values[j];
        }
    }
};

}  // namespace coopmap::localmap::detail
