#include "headmotion/live/sender.h"

namespace headmotion::live {

Status SenderSet::Check(const std::vector<std::string>& urls) {
  for (const std::string& url : urls) HM_RETURN_IF_ERROR(ParseSenderUrl(url));
  return Status::Ok();
}

Result<SenderSet> SenderSet::Open(const std::vector<std::string>& urls,
                                  const SenderOptions& options) {
  std::vector<SenderUrl> parsed;
  for (const std::string& url : urls) {
    Result<SenderUrl> u = ParseSenderUrl(url);
    if (!u) return u.error();
    parsed.push_back(std::move(*u));
  }
  SenderSet set;
  for (const SenderUrl& url : parsed) {
    Result<std::unique_ptr<PoseSender>> sender = OpenSender(url, options);
    if (!sender) {
      set.Close();
      return sender.error();
    }
    set.senders_.push_back(std::move(*sender));
  }
  return set;
}

void SenderSet::Send(const Pose& pose) {
  for (auto& sender : senders_) sender->Send(pose);
}

std::vector<SenderStats> SenderSet::Close() {
  std::vector<SenderStats> stats;
  for (auto& sender : senders_) stats.push_back(sender->Close());
  return stats;
}

}  // namespace headmotion::live
