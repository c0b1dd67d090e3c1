// escapeMarkup: the one escaping of text in SVG, HTML and XML outputs.
#include <gtest/gtest.h>

#include "panflow/core/markup.hpp"

namespace panflow {
namespace {

TEST(EscapeMarkup, EscapesEveryCharacterThatCouldStartOrEndMarkup) {
  EXPECT_EQ(escapeMarkup("<a href=\"x\">Tom & 'Jerry'</a>"),
            "&lt;a href=&quot;x&quot;&gt;Tom &amp; &#39;Jerry&#39;&lt;/a&gt;");
}

TEST(EscapeMarkup, KeepsOtherTextLineBreaksAndUtf8AsTheyAre) {
  EXPECT_EQ(escapeMarkup("plain \u03c9 text"), "plain \u03c9 text");
  EXPECT_EQ(escapeMarkup("line one\nline two\t[run]"), "line one\nline two\t[run]");
  EXPECT_EQ(escapeMarkup(""), "");
}

TEST(EscapeMarkup, AnEscapedAmpersandIsEscapedAgain) {
  // Not idempotent on purpose: text that already looks like an entity is text.
  EXPECT_EQ(escapeMarkup("&amp;"), "&amp;amp;");
}

}  // namespace
}  // namespace panflow
