#include "ema/recording.h"

#include "core/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

namespace artimate::ema {
namespace {

// Sample (f, c) gets position (f, c, f*c) mm-ish values that identify it; orientation,
// quality and extra likewise, so a slice or selection can be checked value by value.
Recording make_recording(int channels, std::int64_t frames) {
  std::vector<std::string> names;
  for (int c = 0; c < channels; ++c) {
    names.push_back("coil" + std::to_string(c));
  }
  Recording rec(names, frames, 200.0);
  rec.set_time_origin_s(1.5);
  rec.enable_orientation();
  rec.set_quality_kind(QualityKind::rms);
  rec.enable_extra();
  for (std::int64_t f = 0; f < frames; ++f) {
    for (int c = 0; c < channels; ++c) {
      rec.position(f, c) = Eigen::Vector3d(double(f), double(c), double(f * c));
      rec.orientation(f, c) = Eigen::Vector3d(0.0, 0.0, 1.0) * double(c + 1);
      rec.quality(f, c) = float(100 * f + c);
      rec.extra(f, c) = float(-f - c);
      rec.set_valid(f, c, (f + c) % 3 != 0);
    }
  }
  rec.metadata()["format"] = "test";
  return rec;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every field, compared exactly (NaN equal to NaN), for "input unchanged" checks.
bool identical(const Recording& a, const Recording& b) {
  if (a.num_frames() != b.num_frames() || a.channel_names() != b.channel_names() ||
      !same_bits(a.sample_rate_hz(), b.sample_rate_hz()) ||
      !same_bits(a.time_origin_s(), b.time_origin_s()) ||
      a.has_orientation() != b.has_orientation() || a.quality_kind() != b.quality_kind() ||
      a.has_extra() != b.has_extra() || a.metadata() != b.metadata()) {
    return false;
  }
  for (std::int64_t f = 0; f < a.num_frames(); ++f) {
    for (int c = 0; c < a.num_channels(); ++c) {
      for (int k = 0; k < 3; ++k) {
        if (!same_bits(a.position(f, c)[k], b.position(f, c)[k])) return false;
        if (a.has_orientation() &&
            !same_bits(a.orientation(f, c)[k], b.orientation(f, c)[k]))
          return false;
      }
      if (a.is_valid(f, c) != b.is_valid(f, c)) return false;
      if (a.quality_kind() != QualityKind::none && !same_bits(a.quality(f, c), b.quality(f, c)))
        return false;
      if (a.has_extra() && !same_bits(a.extra(f, c), b.extra(f, c))) return false;
    }
  }
  return true;
}

TEST(RecordingTest, constructor_allocates_nan_invalid_samples) {
  const Recording rec({"a", "b"}, 3, 250.0);
  EXPECT_EQ(rec.num_frames(), 3);
  EXPECT_EQ(rec.num_channels(), 2);
  EXPECT_DOUBLE_EQ(rec.duration_s(), 3.0 / 250.0);
  EXPECT_FALSE(rec.has_orientation());
  EXPECT_FALSE(rec.has_extra());
  EXPECT_EQ(rec.quality_kind(), QualityKind::none);
  for (std::int64_t f = 0; f < 3; ++f) {
    for (int c = 0; c < 2; ++c) {
      EXPECT_TRUE(rec.position(f, c).array().isNaN().all());
      EXPECT_FALSE(rec.is_valid(f, c));
    }
  }
}

TEST(RecordingTest, constructor_rejects_negative_frames_and_bad_rates) {
  EXPECT_THROW(Recording({"a"}, -1, 100.0), InputError);
  EXPECT_THROW(Recording({"a"}, 1, 0.0), InputError);
  EXPECT_THROW(Recording({"a"}, 1, -5.0), InputError);
  EXPECT_THROW(Recording({"a"}, 1, std::nan("")), InputError);
}

TEST(RecordingTest, time_of_frame_adds_origin) {
  const Recording rec = make_recording(2, 10);
  EXPECT_DOUBLE_EQ(rec.time_s(0), 1.5);
  EXPECT_DOUBLE_EQ(rec.time_s(4), 1.5 + 4.0 / 200.0);
}

TEST(RecordingTest, slice_keeps_the_frame_range_and_moves_the_origin) {
  const Recording rec = make_recording(3, 10);
  const Recording cut = rec.slice(2, 5);
  EXPECT_EQ(cut.num_frames(), 5);
  EXPECT_EQ(cut.channel_names(), rec.channel_names());
  EXPECT_DOUBLE_EQ(cut.time_origin_s(), 1.5 + 2.0 / 200.0);
  EXPECT_DOUBLE_EQ(cut.sample_rate_hz(), 200.0);
  EXPECT_EQ(cut.metadata(), rec.metadata());
  for (std::int64_t f = 0; f < 5; ++f) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(cut.position(f, c), Eigen::Vector3d(double(f + 2), double(c), double((f + 2) * c)));
      EXPECT_EQ(cut.orientation(f, c), rec.orientation(f + 2, c));
      EXPECT_EQ(cut.quality(f, c), float(100 * (f + 2) + c));
      EXPECT_EQ(cut.extra(f, c), float(-(f + 2) - c));
      EXPECT_EQ(cut.is_valid(f, c), (f + 2 + c) % 3 != 0);
    }
  }
}

TEST(RecordingTest, slice_of_zero_frames_and_whole_range) {
  const Recording rec = make_recording(2, 4);
  EXPECT_EQ(rec.slice(4, 0).num_frames(), 0);
  EXPECT_TRUE(identical(rec.slice(0, 4), rec));
}

TEST(RecordingTest, slice_rejects_ranges_outside_the_recording) {
  const Recording rec = make_recording(2, 4);
  const Recording before = rec;
  EXPECT_THROW(rec.slice(-1, 2), InputError);
  EXPECT_THROW(rec.slice(0, -1), InputError);
  EXPECT_THROW(rec.slice(3, 2), InputError);
  EXPECT_THROW(rec.slice(5, 0), InputError);
  EXPECT_TRUE(identical(rec, before));
  try {
    rec.slice(3, 2);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("[3, 5)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("[0, 4)"), std::string::npos) << e.what();
  }
}

TEST(RecordingTest, select_channels_reorders_and_repeats) {
  const Recording rec = make_recording(3, 4);
  const Recording sel = rec.select_channels({2, 0, 2});
  EXPECT_EQ(sel.channel_names(), (std::vector<std::string>{"coil2", "coil0", "coil2"}));
  EXPECT_EQ(sel.num_frames(), 4);
  EXPECT_DOUBLE_EQ(sel.time_origin_s(), 1.5);
  EXPECT_EQ(sel.metadata(), rec.metadata());
  const int source[] = {2, 0, 2};
  for (std::int64_t f = 0; f < 4; ++f) {
    for (int d = 0; d < 3; ++d) {
      const int c = source[d];
      EXPECT_EQ(sel.position(f, d), rec.position(f, c));
      EXPECT_EQ(sel.orientation(f, d), rec.orientation(f, c));
      EXPECT_EQ(sel.quality(f, d), rec.quality(f, c));
      EXPECT_EQ(sel.extra(f, d), rec.extra(f, c));
      EXPECT_EQ(sel.is_valid(f, d), rec.is_valid(f, c));
    }
  }
}

TEST(RecordingTest, select_channels_keeps_absent_parts_absent) {
  Recording rec({"a", "b"}, 2, 100.0);
  const Recording sel = rec.select_channels({1});
  EXPECT_FALSE(sel.has_orientation());
  EXPECT_FALSE(sel.has_extra());
  EXPECT_EQ(sel.quality_kind(), QualityKind::none);
}

TEST(RecordingTest, select_channels_rejects_out_of_range_indices) {
  const Recording rec = make_recording(3, 2);
  const Recording before = rec;
  EXPECT_THROW(rec.select_channels({0, 3}), InputError);
  EXPECT_THROW(rec.select_channels({-1}), InputError);
  EXPECT_TRUE(identical(rec, before));
}

TEST(RecordingTest, channel_index_finds_exact_names) {
  const Recording rec = make_recording(3, 1);
  EXPECT_EQ(rec.channel_index("coil1"), 1);
  EXPECT_EQ(rec.find_channel("coil2"), 2);
  EXPECT_EQ(rec.find_channel("Coil2"), -1);
}

TEST(RecordingTest, channel_index_error_lists_the_channels) {
  const Recording rec = make_recording(3, 1);
  try {
    rec.channel_index("TTipC");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'TTipC'"), std::string::npos) << what;
    EXPECT_NE(what.find("coil0, coil1, coil2"), std::string::npos) << what;
  }
}

TEST(RecordingTest, set_channel_name_rejects_bad_index) {
  Recording rec = make_recording(2, 1);
  const Recording before = rec;
  EXPECT_THROW(rec.set_channel_name(2, "x"), InputError);
  EXPECT_THROW(rec.set_channel_name(-1, "x"), InputError);
  EXPECT_TRUE(identical(rec, before));
  rec.set_channel_name(1, "TTipC");
  EXPECT_EQ(rec.channel_index("TTipC"), 1);
}

TEST(RecordingTest, invalid_fraction_counts_invalid_frames_per_channel) {
  const Recording rec = make_recording(3, 9);
  // valid iff (f + c) % 3 != 0: exactly 3 of 9 frames are invalid in each channel.
  for (int c = 0; c < 3; ++c) {
    EXPECT_DOUBLE_EQ(rec.invalid_fraction(c), 3.0 / 9.0);
  }
  Recording one({"a"}, 4, 100.0);
  EXPECT_DOUBLE_EQ(one.invalid_fraction(0), 1.0);
  one.set_valid(2, 0, true);
  EXPECT_DOUBLE_EQ(one.invalid_fraction(0), 0.75);
  const Recording empty({"a"}, 0, 100.0);
  EXPECT_DOUBLE_EQ(empty.invalid_fraction(0), 0.0);
}

TEST(RecordingTest, quality_kind_none_frees_storage) {
  Recording rec({"a"}, 2, 100.0);
  rec.set_quality_kind(QualityKind::ndi_status);
  EXPECT_TRUE(std::isnan(rec.quality(0, 0)));
  rec.quality(1, 0) = 55.0f;
  rec.set_quality_kind(QualityKind::rms);
  EXPECT_EQ(rec.quality(1, 0), 55.0f); // switching kinds keeps the values
  rec.set_quality_kind(QualityKind::none);
  EXPECT_EQ(rec.quality_kind(), QualityKind::none);
}


// ---- the sample allocator (detail::allocate_samples) -------------------------------------

// Sizes on both sides of the thresholds: operator new below 128 KiB, page-granular mappings
// up to 2 MiB, 2 MiB-aligned huge-page mappings from there on.
TEST(SampleAllocatorTest, blocks_are_aligned_writable_and_disjoint) {
  const std::vector<std::size_t> sizes = {1,       1024,          (128u << 10) - 1, 128u << 10,
                                          1u << 20, (1u << 20) + 3, 2u << 20,         (5u << 20) + 7};
  std::vector<unsigned char*> blocks;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    auto* p = static_cast<unsigned char*>(detail::allocate_samples(sizes[i]));
    ASSERT_NE(p, nullptr);
    const auto address = reinterpret_cast<std::uintptr_t>(p);
    EXPECT_EQ(address % alignof(std::max_align_t), 0u) << sizes[i];
#if defined(__linux__)
    if (sizes[i] >= (2u << 20)) {
      EXPECT_EQ(address % (2u << 20), 0u) << "huge-page block of " << sizes[i] << " bytes";
    } else if (sizes[i] >= (128u << 10)) {
      EXPECT_EQ(address % 4096u, 0u) << "mapped block of " << sizes[i] << " bytes";
    }
#endif
    std::memset(p, int(i + 1), sizes[i]); // every byte writable
    blocks.push_back(p);
  }
  // No block overwrote another: each still holds its own byte everywhere.
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    const unsigned char expected = static_cast<unsigned char>(i + 1);
    EXPECT_EQ(blocks[i][0], expected);
    EXPECT_EQ(blocks[i][sizes[i] / 2], expected);
    EXPECT_EQ(blocks[i][sizes[i] - 1], expected);
  }
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    detail::deallocate_samples(blocks[i], sizes[i]);
  }
  detail::deallocate_samples(nullptr, 12345); // a no-op, as for operator delete
}

#if defined(__linux__)
TEST(SampleAllocatorTest, a_freed_large_block_is_reused_for_the_same_size) {
  const std::size_t bytes = (3u << 20) + 100;
  void* first = detail::allocate_samples(bytes);
  detail::deallocate_samples(first, bytes);
  void* second = detail::allocate_samples(bytes); // same mapped length: from the cache
  EXPECT_EQ(second, first);
  detail::deallocate_samples(second, bytes);
}

TEST(SampleAllocatorTest, more_freed_blocks_than_the_cache_keeps_are_all_usable_again) {
  // 24 blocks of 4 MiB: the cache keeps at most 16 (64 MiB); the rest are unmapped. All of
  // them must be allocatable and writable again afterwards, whichever way they came back.
  const std::size_t bytes = 4u << 20;
  std::vector<void*> blocks;
  for (int round = 0; round < 2; ++round) {
    for (int i = 0; i < 24; ++i) {
      void* p = detail::allocate_samples(bytes);
      std::memset(p, round * 24 + i, bytes);
      blocks.push_back(p);
    }
    for (int i = 0; i < 24; ++i) {
      const auto* p = static_cast<const unsigned char*>(blocks[std::size_t(i)]);
      EXPECT_EQ(p[0], static_cast<unsigned char>(round * 24 + i));
      EXPECT_EQ(p[bytes - 1], static_cast<unsigned char>(round * 24 + i));
    }
    for (void* p : blocks) {
      detail::deallocate_samples(p, bytes);
    }
    blocks.clear();
  }
}
#endif

TEST(SampleAllocatorTest, a_recording_on_a_reused_block_starts_nan_and_invalid) {
  // 60 s × 16 channels at 250 Hz: every array is a mapped block. The first recording dirties
  // its blocks; the second, same shape, gets them back from the cache and must still start
  // with NaN positions and invalid samples.
  const std::vector<std::string> names(16, "coil");
  const std::int64_t frames = 60 * 250;
  {
    Recording dirty(names, frames, 250.0, RecordingParts{true, QualityKind::rms, true, false});
    dirty.positions().setConstant(1.0);
    dirty.orientations().setConstant(2.0);
    dirty.qualities().setConstant(3.0f);
    dirty.extras().setConstant(4.0f);
    dirty.valid_mask().setConstant(1);
  }
  const Recording fresh(names, frames, 250.0, RecordingParts{true, QualityKind::rms, true, false});
  EXPECT_TRUE(fresh.positions().array().isNaN().all());
  EXPECT_TRUE(fresh.orientations().array().isNaN().all());
  EXPECT_TRUE(fresh.qualities().array().isNaN().all());
  EXPECT_TRUE(fresh.extras().array().isNaN().all());
  EXPECT_EQ(fresh.valid_mask().cast<int>().sum(), 0);
}

TEST(SampleAllocatorTest, copies_of_large_recordings_are_independent) {
  Recording a = make_recording(16, 20000); // 7.7 MB of positions: huge-page blocks
  const Recording copy = a;
  EXPECT_TRUE(identical(a, copy));
  a.position(19999, 15).x() = -7.0;
  a.set_valid(0, 0, true);
  EXPECT_EQ(copy.position(19999, 15).x(), 19999.0);
  EXPECT_FALSE(copy.is_valid(0, 0));
  Recording moved = std::move(a);
  EXPECT_EQ(moved.position(19999, 15).x(), -7.0);
  EXPECT_EQ(moved.num_frames(), 20000);
}

} // namespace
} // namespace artimate::ema
