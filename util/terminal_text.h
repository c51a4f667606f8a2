#pragma once

#include <string>
#include <string_view>

namespace vo {

// Text from datasets and methods (scene names, sequence ids, tags, failure
// reasons, a backend's error string) made safe to print: every C0 control
// byte (0x00-0x1F), DEL (0x7F) and every C1 control (U+0080-U+009F, which
// terminals act on like ESC [) becomes a visible escape such as "\x1b" (so an ESC sequence in a
// scene name cannot recolour, retitle or clear the terminal). Printable
// text, valid UTF-8 included, is unchanged; a byte that is not valid UTF-8
// becomes "\xNN" too, so the output is always valid UTF-8. With
// `keep_newlines` '\n', '\r' and '\t' stay as they are, for the report
// formats, which give line breaks their own form.
//
// The one escape for terminals and logs; the report formats (reports/escaping.h)
// apply it before their own escaping.
std::string EscapeControlCharacters(std::string_view text, bool keep_newlines = false);

// True when EscapeControlCharacters would change nothing (the common case,
// checked without allocating).
bool IsCleanText(std::string_view text, bool keep_newlines = false);

}  // namespace vo
