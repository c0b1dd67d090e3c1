// FailureKind: one name table, written as a "[kind]" prefix and read back
// from a stored diagnosis.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "panflow/core/error.hpp"
#include "panflow/core/failure_kind.hpp"

namespace panflow {
namespace {

constexpr FailureKind kAll[] = {FailureKind::Overlap, FailureKind::Escape, FailureKind::Nan,
                                FailureKind::Energy,  FailureKind::Storm,  FailureKind::Time,
                                FailureKind::Grid,    FailureKind::Budget, FailureKind::Output,
                                FailureKind::Failed};

TEST(FailureKind, EveryKindHasItsOwnNameAndReadsBackFromItsDiagnosis) {
  std::set<std::string_view> names;
  for (FailureKind kind : kAll) {
    names.insert(nameOf(kind));
    EXPECT_EQ(failureKindOfText(failureText(kind, "what went wrong")), kind) << nameOf(kind);
  }
  EXPECT_EQ(names.size(), std::size(kAll));
}

TEST(FailureKind, TheDiagnosisIsTheKindInBracketsThenTheMessage) {
  EXPECT_EQ(failureText(FailureKind::Storm, "too many events"), "[storm] too many events");
  EXPECT_EQ(nameOf(std::optional<FailureKind>()), "");
  EXPECT_EQ(nameOf(std::optional<FailureKind>(FailureKind::Nan)), "nan");
}

TEST(FailureKind, ATextWithoutAKnownKindIsTheGenericFailure) {
  EXPECT_EQ(failureKindOfText("replica 2 (seed 8): [storm] too many events"), FailureKind::Failed);
  EXPECT_EQ(failureKindOfText("[wobble] unknown"), FailureKind::Failed);
  EXPECT_EQ(failureKindOfText("[storm"), FailureKind::Failed);
  EXPECT_EQ(failureKindOfText(""), FailureKind::Failed);
  EXPECT_EQ(failureKindOfText("[escape]"), FailureKind::Escape);
}

TEST(FailureKind, APhysicsErrorCarriesItsKind) {
  const PhysicsError e(FailureKind::Overlap, 3, 0.5, "particles 3 and 4 overlap");
  EXPECT_EQ(e.kind(), FailureKind::Overlap);
  EXPECT_STREQ(e.what(), "particles 3 and 4 overlap");
}

}  // namespace
}  // namespace panflow
