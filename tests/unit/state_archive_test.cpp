#include "core/state_archive.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "core/ring_buffer.hpp"

using namespace pdr;

namespace {

struct Inner {
  double x = 0;
  std::optional<int> maybe;

  template <class A>
  void visit_state(A& a) {
    a(x, maybe);
  }
};

enum class Colour { Red, Green };

struct Everything {
  int i = 0;
  bool b = false;
  Colour colour = Colour::Red;
  std::string text;
  double pair[2] = {0, 0};
  std::array<Inner, 2> inners{};
  std::vector<double> fixed = std::vector<double>(3);
  Eigen::Vector3d v{0, 0, 0};
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  RingBuffer<double> ring{4};
  std::optional<Inner> inner;

  template <class A>
  void visit_state(A& a) {
    a(i, b, colour, text, pair, inners, fixed, v, m, q, ring, inner);
  }
};

Everything filled() {
  Everything e;
  e.i = -7;
  e.b = true;
  e.colour = Colour::Green;
  e.text = std::string("with a \0 inside", 15);
  e.pair[0] = std::numeric_limits<double>::quiet_NaN();
  e.pair[1] = -0.0;
  e.inners[1] = {2.5, 3};
  e.fixed = {1, 2, 3};
  e.v = {1e-300, 2, 3};
  e.m << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  e.q = Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5);
  for (double d : {1.0, 2.0, 3.0, 4.0, 5.0, 6.0}) e.ring.push_back(d);  // wraps: 3, 4, 5, 6
  e.inner = Inner{std::numeric_limits<double>::infinity(), std::nullopt};
  return e;
}

std::string bytes_of(const Everything& e) {
  StateWriter w;
  w(e);
  return w.take();
}

struct Counts {
  std::int32_t a = 1, b = 2;
  template <class A>
  void visit_state(A& archive) {
    archive(a, b);
  }
};

// As many bytes as Counts, of other types.
struct Levels {
  float a = 0;
  std::int32_t b = 0;
  template <class A>
  void visit_state(A& archive) {
    archive(a, b);
  }
};

}  // namespace

TEST(StateArchiveTest, EveryKindOfMemberComesBackBitForBit) {
  const std::string bytes = bytes_of(filled());
  Everything back;
  StateReader r(bytes);
  r(back);
  r.finish();
  EXPECT_EQ(back.i, -7);
  EXPECT_TRUE(back.b);
  EXPECT_EQ(back.colour, Colour::Green);
  EXPECT_EQ(back.text, std::string("with a \0 inside", 15));
  EXPECT_TRUE(std::isnan(back.pair[0]));
  EXPECT_TRUE(std::signbit(back.pair[1]));
  EXPECT_EQ(back.inners[1].x, 2.5);
  EXPECT_EQ(back.inners[1].maybe, 3);
  EXPECT_FALSE(back.inners[0].maybe);
  EXPECT_EQ(back.fixed, (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(back.v, filled().v);
  EXPECT_EQ(back.m, filled().m);
  EXPECT_EQ(back.q.coeffs(), filled().q.coeffs());
  ASSERT_EQ(back.ring.size(), 4u);
  EXPECT_EQ(back.ring.front(), 3.0);
  EXPECT_EQ(back.ring.back(), 6.0);
  ASSERT_TRUE(back.inner);
  EXPECT_EQ(back.inner->x, std::numeric_limits<double>::infinity());
  EXPECT_FALSE(back.inner->maybe);
  // Written again, the same bytes: nothing is lost or added on the way.
  EXPECT_EQ(bytes_of(back), bytes);
}

TEST(StateArchiveTest, ATruncatedOrOverlongStateIsRefused) {
  const std::string bytes = bytes_of(filled());
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    Everything back;
    EXPECT_THROW(
        {
          StateReader r(std::string_view(bytes).substr(0, n));
          r(back);
          r.finish();
        },
        std::invalid_argument)
        << n << " of " << bytes.size() << " bytes";
  }
  Everything back;
  const std::string longer = bytes + "x";
  StateReader r(longer);
  r(back);
  EXPECT_THROW(r.finish(), std::invalid_argument);
}

TEST(StateArchiveTest, AStateOfOtherSizesOrAnotherVersionIsRefused) {
  const std::string bytes = bytes_of(filled());
  Everything other_ring;
  other_ring.ring = RingBuffer<double>(5);
  EXPECT_THROW(StateReader{bytes}(other_ring), std::invalid_argument);
  Everything other_vector;
  other_vector.fixed.resize(4);
  EXPECT_THROW(StateReader{bytes}(other_vector), std::invalid_argument);
  std::string other_version = bytes;
  other_version[0] = static_cast<char>(other_version[0] + 1);
  EXPECT_THROW(StateReader{other_version}, std::invalid_argument);
}

// The same number of bytes, of other types (a build whose member lists changed): refused.
TEST(StateArchiveTest, AStateOfOtherTypesIsRefused) {
  StateWriter w;
  w(Counts{});
  const std::string bytes = w.take();
  Levels other;
  StateReader r(bytes);
  r(other);
  EXPECT_THROW(r.finish(), std::invalid_argument);
  Counts same;
  StateReader again(bytes);
  again(same);
  again.finish();
  EXPECT_EQ(same.b, 2);
}

TEST(StateArchiveTest, AByteThatIsNotABoolIsRefused) {
  StateWriter w;
  w(std::uint8_t{2});
  bool b = false;
  const std::string bytes = w.take();
  EXPECT_THROW(StateReader{bytes}(b), std::invalid_argument);
}
