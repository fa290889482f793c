#include "server/model_store.hpp"

#include <chrono>
#include <ctime>

namespace annulus::server {

std::string utcNowIso8601() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

ModelStore::ModelStore(Loader loader) : loader_(std::move(loader)) {}

void ModelStore::setServingListener(ServingListener listener) {
  std::lock_guard lock(loadMutex_);
  listener_ = std::move(listener);
}

std::shared_ptr<const LoadedModel> ModelStore::load(const std::string& path) {
  return install(loader_(path), path);
}

std::shared_ptr<const LoadedModel> ModelStore::install(std::shared_ptr<const Advisor> advisor,
                                                       const std::string& path) {
  std::lock_guard lock(loadMutex_);
  // Everything that can fail happens here, before the swap.
  auto loaded = std::make_shared<LoadedModel>();
  loaded->advisor = std::move(advisor);
  loaded->info = loaded->advisor->info();
  if (loaded->info.path.empty()) loaded->info.path = path;
  loaded->loadedAt = utcNowIso8601();
  std::shared_ptr<const LoadedModel> next = std::move(loaded);
  if (listener_) listener_(false);
  current_.store(next);
  if (listener_) listener_(true);
  return next;
}

}  // namespace annulus::server
