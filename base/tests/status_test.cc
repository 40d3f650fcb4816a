#include "fs/base/status.h"

#include <gtest/gtest.h>

#include <cerrno>
#include <memory>
#include <string>

#include "fs/base/frame_size.h"
#include "fs/base/ring.h"

namespace fs {
namespace {

Status FailWith(StatusCode code) { return {code, "named thing: what went wrong (the fix)"}; }

Result<int> Half(int n) {
  if (n % 2 != 0) return Status::InvalidArgument(std::to_string(n) + " is odd");
  return n / 2;
}

Status QuarterInto(int n, int& out) {
  FS_TRY_ASSIGN(const int half, Half(n));
  FS_TRY_ASSIGN(out, Half(half));
  return {};
}

Status TryBoth(StatusCode first, StatusCode second, int& reached) {
  reached = 0;
  FS_TRY(FailWith(first));
  reached = 1;
  FS_TRY(FailWith(second));
  reached = 2;
  return {};
}

TEST(Status, DefaultIsOkWithNoMessage) {
  const Status s;
  EXPECT_TRUE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kOk);
  EXPECT_TRUE(s.message().empty());
}

TEST(Status, CarriesItsCodeAndMessage) {
  const Status s = Status::PermissionDenied("cannot open /dev/gpiochip0 (add the user to gpio)");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kPermissionDenied);
  EXPECT_EQ(s.message(), "cannot open /dev/gpiochip0 (add the user to gpio)");
  EXPECT_STREQ(StatusCodeName(s.code()), "permission_denied");
}

TEST(Status, WithPrefixKeepsTheCodeAndLeavesOkAlone) {
  const Status s = Status::NotFound("x.toml not found").WithPrefix("wearer profile ");
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_EQ(s.message(), "wearer profile x.toml not found");
  EXPECT_TRUE(Status().WithPrefix("ignored ").message().empty());
}

TEST(Status, ErrnoMapsToTheCodeAPersonWouldExpect) {
  EXPECT_EQ(Status::FromErrno(ENOENT, "m").code(), StatusCode::kNotFound);
  EXPECT_EQ(StatusCodeFromErrno(ENODEV), StatusCode::kNotFound);
  EXPECT_EQ(StatusCodeFromErrno(EACCES), StatusCode::kPermissionDenied);
  EXPECT_EQ(StatusCodeFromErrno(EPERM), StatusCode::kPermissionDenied);
  EXPECT_EQ(StatusCodeFromErrno(EBUSY), StatusCode::kUnavailable);
  EXPECT_EQ(StatusCodeFromErrno(ENOSPC), StatusCode::kResourceExhausted);
  EXPECT_EQ(StatusCodeFromErrno(EINVAL), StatusCode::kInvalidArgument);
  EXPECT_EQ(StatusCodeFromErrno(EIO), StatusCode::kDataLoss);
  EXPECT_EQ(StatusCodeFromErrno(0), StatusCode::kUnknown);  // never reads as ok
}

TEST(Status, EveryCodeHasItsOwnName) {
  std::string seen;
  for (int c = 0; c <= static_cast<int>(StatusCode::kDataLoss); ++c) {
    const std::string name = StatusCodeName(static_cast<StatusCode>(c));
    EXPECT_EQ(seen.find("," + name + ","), std::string::npos) << name << " twice";
    seen += "," + name + ",";
  }
}

TEST(Result, HoldsAValueOrTheStatusWhyNot) {
  const Result<int> good = Half(8);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(good.value(), 4);
  EXPECT_TRUE(good.status().ok());
  const Result<int> bad = Half(7);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.status().message(), "7 is odd");
}

TEST(Result, AnOkStatusWithoutAValueIsABugNotASuccess) {
  const Result<int> r = Status();
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInternal);
}

TEST(Result, MovesAMoveOnlyValueOut) {
  Result<std::unique_ptr<int>> r = std::make_unique<int>(5);
  ASSERT_TRUE(r.ok());
  std::unique_ptr<int> p = std::move(r).value();
  EXPECT_EQ(*p, 5);
}

TEST(Try, ReturnsTheFirstFailureAndStopsThere) {
  int reached = -1;
  EXPECT_EQ(TryBoth(StatusCode::kNotFound, StatusCode::kDataLoss, reached).code(),
            StatusCode::kNotFound);
  EXPECT_EQ(reached, 0);
  EXPECT_EQ(TryBoth(StatusCode::kOk, StatusCode::kDataLoss, reached).code(), StatusCode::kDataLoss);
  EXPECT_EQ(reached, 1);
  EXPECT_TRUE(TryBoth(StatusCode::kOk, StatusCode::kOk, reached).ok());
  EXPECT_EQ(reached, 2);
}

TEST(TryAssign, DeclaresOrAssignsTheValueOrReturnsTheStatus) {
  int out = 0;
  EXPECT_TRUE(QuarterInto(12, out).ok());
  EXPECT_EQ(out, 3);
  out = -1;
  const Status s = QuarterInto(6, out);  // 6 / 2 = 3 is odd
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "3 is odd");
  EXPECT_EQ(out, -1);  // not assigned
}

TEST(Constants, ReferenceFrameAndRingOrder) {
  EXPECT_DOUBLE_EQ(ReferenceScale(kReferenceWidthPx), 1.0);
  EXPECT_DOUBLE_EQ(ReferenceScale(1280), 2.0);
  EXPECT_LE(kReferenceWidthPx, kMaxFrameWidth);
  EXPECT_STREQ(TactorName(LineOf(Tactor::kUp)), "up");
  EXPECT_STREQ(TactorName(LineOf(Tactor::kRight)), "right");
  EXPECT_STREQ(TactorName(LineOf(Tactor::kDown)), "down");
  EXPECT_STREQ(TactorName(LineOf(Tactor::kLeft)), "left");
  EXPECT_STREQ(TactorName(kTactorCount), "?");
}

}  // namespace
}  // namespace fs
