#pragma once
// Text that comes from files and the command line, on its way into JSON
// (run.json, stats) and onto a terminal. Input strings are checked as UTF-8
// where they are read (a config's strings, the command line's paths), so that
// nothing fails later, after GL has started; whatever is printed goes through
// printableText, so that a glTF name holding terminal escapes is shown, not
// obeyed.
#include <string>
#include <string_view>

namespace vpl {

// True when `text` is well-formed UTF-8 (no overlong forms, no surrogates,
// nothing past U+10FFFF).
bool isUtf8(std::string_view text);

// `text` with every control character (C0 but newline and tab, DEL, and the
// C1 controls U+0080..U+009F) and every byte that is not part of well-formed
// UTF-8 written as \xNN.
std::string printableText(std::string_view text);

// For a name or value quoted in a message (a grid name, a --sbatch option): as
// printableText, with newline and tab escaped too.
std::string printableName(std::string_view text);

}  // namespace vpl
