#include <optional>
#include <set>
#include <string_view>

#include "headmotion/core/text.h"
#include "headmotion/live/sender.h"

namespace headmotion::live {
namespace {

struct SchemeInfo {
  const char* name;
  Scheme scheme;
  int default_port;  // 0: the port must be given.
  std::set<std::string> query_keys;
};

const std::vector<SchemeInfo>& Schemes() {
  static const std::vector<SchemeInfo> schemes = {
      {"vmc", Scheme::kVmc, 39539, {}},
      {"osc", Scheme::kOsc, 9000, {"position", "rotation", "quaternion"}},
      {"opentrack", Scheme::kOpenTrack, 4242, {}},
      {"livelink", Scheme::kLiveLink, 11111, {"subject", "device", "fps"}},
      {"ws", Scheme::kWebSocket, 0, {}},
  };
  return schemes;
}

Error UrlError(const std::string& url, const std::string& message) {
  return MakeError(ErrorCode::kInvalidArgument, "", "", "--send " + url + ": " + message);
}

std::string SchemeList() {
  std::string list = "jsonl";
  for (const SchemeInfo& s : Schemes()) list += std::string(", ") + s.name;
  return list;
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::optional<std::string> PercentDecode(std::string_view text) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '%') {
      out += text[i];
      continue;
    }
    if (i + 2 >= text.size()) return std::nullopt;
    const int hi = HexValue(text[i + 1]), lo = HexValue(text[i + 2]);
    if (hi < 0 || lo < 0) return std::nullopt;
    out += static_cast<char>(hi * 16 + lo);
    i += 2;
  }
  return out;
}

}  // namespace

const char* SchemeName(Scheme scheme) {
  if (scheme == Scheme::kJsonl) return "jsonl";
  for (const SchemeInfo& s : Schemes()) {
    if (s.scheme == scheme) return s.name;
  }
  return "?";
}

Result<SenderUrl> ParseSenderUrl(const std::string& text) {
  SenderUrl url;
  url.text = text;
  if (text.rfind("jsonl:", 0) == 0) {
    url.scheme = Scheme::kJsonl;
    url.path = text.substr(6);
    if (url.path.empty()) return UrlError(text, "name a file or '-' after 'jsonl:'");
    return url;
  }
  const size_t colon = text.find("://");
  if (colon == std::string::npos) {
    return UrlError(text, "not a URL (expected SCHEME://HOST:PORT or jsonl:FILE; schemes: " +
                              SchemeList() + ")");
  }
  const std::string name = ToLower(text.substr(0, colon));
  const SchemeInfo* info = nullptr;
  for (const SchemeInfo& s : Schemes()) {
    if (name == s.name) info = &s;
  }
  if (!info) {
    return UrlError(text, "unknown scheme '" + name + "' (schemes: " + SchemeList() + ")");
  }
  url.scheme = info->scheme;
  std::string rest = text.substr(colon + 3);
  std::string query;
  if (const size_t q = rest.find('?'); q != std::string::npos) {
    query = rest.substr(q + 1);
    rest = rest.substr(0, q);
  }
  if (!rest.empty() && rest.back() == '/') rest.pop_back();
  if (rest.find('/') != std::string::npos) return UrlError(text, "a path is not supported");
  std::string port_text;
  if (!rest.empty() && rest.front() == '[') {  // [IPv6]:port
    const size_t close = rest.find(']');
    if (close == std::string::npos) return UrlError(text, "unclosed '[' in the host");
    url.host = rest.substr(1, close - 1);
    const std::string after = rest.substr(close + 1);
    if (!after.empty()) {
      if (after.front() != ':') return UrlError(text, "expected ':PORT' after ']'");
      port_text = after.substr(1);
      if (port_text.empty()) return UrlError(text, "empty port");
    }
  } else if (const size_t c = rest.rfind(':'); c != std::string::npos) {
    url.host = rest.substr(0, c);
    port_text = rest.substr(c + 1);
    if (port_text.empty()) return UrlError(text, "empty port");
  } else {
    url.host = rest;
  }
  // A server with no host named binds the loopback interface only.
  if (url.host.empty() && url.scheme == Scheme::kWebSocket) url.host = "127.0.0.1";
  if (url.host.empty()) {
    return UrlError(text, "no host (e.g. " + std::string(info->name) + "://127.0.0.1" +
                              (info->default_port ? "" : ":PORT") + ")");
  }
  if (port_text.empty()) {
    if (info->default_port == 0) return UrlError(text, "name the port (e.g. :8765)");
    url.port = info->default_port;
  } else {
    const std::optional<long long> port = ParseInt(port_text);
    const long long lowest = url.scheme == Scheme::kWebSocket ? 0 : 1;
    if (!port) return UrlError(text, "port '" + port_text + "' is not a number");
    if (*port < lowest || *port > 65535) {
      return UrlError(text, "port " + port_text + " out of range (" + std::to_string(lowest) +
                                "..65535)");
    }
    url.port = static_cast<int>(*port);
  }
  if (!query.empty()) {
    for (std::string_view item : Split(query, '&')) {
      const size_t eq = item.find('=');
      const std::string key(item.substr(0, eq));
      if (!info->query_keys.count(key)) {
        std::string keys;
        for (const std::string& k : info->query_keys) keys += (keys.empty() ? "" : ", ") + k;
        return UrlError(text, "unknown option '" + key + "' (" +
                                  (keys.empty() ? "this scheme takes none" : "options: " + keys) +
                                  ")");
      }
      if (url.query.count(key)) return UrlError(text, "option '" + key + "' given twice");
      std::optional<std::string> value =
          PercentDecode(eq == std::string_view::npos ? "" : item.substr(eq + 1));
      if (!value) return UrlError(text, "bad percent escape in option '" + key + "'");
      url.query[key] = *value;
    }
  }
  return url;
}

}  // namespace headmotion::live
