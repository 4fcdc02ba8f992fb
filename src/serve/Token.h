// The session token of brickray serve: fresh random bytes per run, compared in constant time, and
// where a request carries it (the ?token= query parameter or the brickray_token cookie).
#pragma once
#include <optional>
#include <string>
#include <string_view>

namespace br {

// 32 bytes from std::random_device as 64 lower-case hex digits.
std::string makeToken();
// Compares without a data-dependent early exit: the time depends only on the lengths.
bool tokensEqual(std::string_view given, std::string_view expected);

// The value of `name` in a query string "a=1&b=2" (percent-decoded), or nullopt.
std::optional<std::string> queryParam(std::string_view query, std::string_view name);
// The value of cookie `name` in a Cookie header "a=1; b=2", or nullopt.
std::optional<std::string> cookieValue(std::string_view header, std::string_view name);
// %XX and (in queries) '+' decoded; nullopt on a malformed escape.
std::optional<std::string> percentDecode(std::string_view s, bool plusIsSpace = false);

// Whether a request is allowed in, from the token it carries.
enum class Access { Granted, GrantedByQuery, Missing, Wrong };
// The query's token wins over the cookie (a cookie of an earlier run on the same host must not
// shadow the URL just opened). GrantedByQuery: the response sets the cookie.
Access checkAccess(std::string_view query, std::string_view cookieHeader, const std::string& token);

}  // namespace br
