#pragma once
// Text of TOML values for error messages, shared by the scenario, sweep and batch file readers:
// every InputError of a file names the value as the user wrote it and what type it is.
#include <toml++/toml.h>

#include <string>
#include <string_view>
#include <vector>

namespace lotus::studies::toml_text {

using Keys = std::vector<std::string>;

/// The items joined by `sep`.
std::string join(const Keys& v, const char* sep = ", ");
bool contains(const Keys& v, std::string_view x);
/// Shortest text that reads back to the same double (0.48, not 0.47999999999999998).
std::string number_text(double v);
/// A value as the user would write it ("a table", "[1, 2]", "\"text\"", 3.5, ...).
std::string text_of(const toml::node& n);
/// Line `line` (from 1) of `text`, for the message of a syntax error; "" past the end.
std::string line_text(std::string_view text, std::size_t line);
/// "a string", "an integer", "a number", ... for "must be a number, not a string".
std::string type_name(const toml::node& n);

}  // namespace lotus::studies::toml_text
