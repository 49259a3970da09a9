// Text from files on its way to a terminal and to JSON (pipeline/text.h): a
// glTF material named "\u001b[2J\u001b]0;PWNED\u0007" cleared the screen of
// `inspect`; a config string in Latin-1 failed after GL had started with
// nlohmann's "invalid UTF-8 byte".
#include "pipeline/text.h"

#include <gtest/gtest.h>

namespace vpl {
namespace {

TEST(Text, PrintableTextShowsControlsAndBrokenBytesAsEscapes) {
    EXPECT_EQ(printableText("\x1b[2J\x1b]0;PWNED\x07"), "\\x1b[2J\\x1b]0;PWNED\\x07");
    EXPECT_EQ(printableText("amphora\tline\nnext"), "amphora\tline\nnext");  // tab and newline stay
    EXPECT_EQ(printableText("caf\xe9"), "caf\\xe9");                         // Latin-1, not UTF-8
    EXPECT_EQ(printableText("\xc2\x9b" "31m"), "\\xc2\\x9b31m");            // C1 CSI, as UTF-8
    EXPECT_EQ(printableText("\x7f"), "\\x7f");
    EXPECT_EQ(printableText("Löwe 獅子 🦁"), "Löwe 獅子 🦁");
    // A name quoted in a message loses its line breaks too.
    EXPECT_EQ(printableName("--partition=x\ntouch pwned\t"), "--partition=x\\x0atouch pwned\\x09");
    EXPECT_EQ(printableName("Löwe"), "Löwe");
}

TEST(Text, IsUtf8RefusesMalformedSequences) {
    EXPECT_TRUE(isUtf8("plain ascii"));
    EXPECT_TRUE(isUtf8("Löwe 獅子 🦁"));
    EXPECT_TRUE(isUtf8(""));
    EXPECT_FALSE(isUtf8("caf\xe9"));              // a lone Latin-1 byte
    EXPECT_FALSE(isUtf8("\xc0\xaf"));             // overlong '/'
    EXPECT_FALSE(isUtf8("\xed\xa0\x80"));         // a surrogate
    EXPECT_FALSE(isUtf8("\xf4\x90\x80\x80"));     // past U+10FFFF
    EXPECT_FALSE(isUtf8("\xe2\x82"));             // cut short
}

}  // namespace
}  // namespace vpl
