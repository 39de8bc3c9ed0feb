#pragma once
// Text form of doubles shared by the text writers (TUM, YAML, JSON), so that every number
// sparse_nav writes reads back as the identical double.

#include <string>
#include <string_view>

namespace sparse_nav::io {

/// The shortest decimal that parses back to exactly `v` (std::to_chars), e.g. "0.1", "910",
/// "1.2345678901234567e+20". Non-finite values give "nan", "inf", "-inf"; callers that need
/// something else (JSON) handle them first.
std::string formatDouble(double v);

/// Parses all of `text` (no surrounding whitespace; an optional leading '+') as a double,
/// independent of the C locale (a German locale must not turn "0.5" into 0). False on any
/// leftover character or out-of-range value. "nan"/"inf" parse; callers check finiteness.
bool parseDouble(std::string_view text, double& value);

}  // namespace sparse_nav::io
