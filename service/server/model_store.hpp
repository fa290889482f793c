#pragma once
// The active reduced-order model, swapped atomically on reload. A call takes a shared_ptr to the
// model it started with, so in-flight calls finish on the old model while new ones see the new.
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "annulus/advisory/advisor.hpp"

namespace annulus::server {

struct LoadedModel {
  std::shared_ptr<const Advisor> advisor;
  ModelInfo info;
  std::string loadedAt;  // ISO 8601, UTC
};

class ModelStore {
 public:
  // Reads and validates a model file; throws InputError naming what is wrong.
  using Loader = std::function<std::shared_ptr<const Advisor>(const std::string& path)>;
  // Called around the swap: false just before it (health NOT_SERVING), true once it is done.
  using ServingListener = std::function<void(bool serving)>;

  explicit ModelStore(Loader loader = &Advisor::fromFile);

  // The model new calls use; null while none is loaded.
  std::shared_ptr<const LoadedModel> current() const { return current_.load(); }

  // Loads `path` completely (validation included) before touching the active model, then swaps.
  // A bad file throws InputError and the active model keeps serving. Reloads are serialised.
  std::shared_ptr<const LoadedModel> load(const std::string& path);
  // Makes an already loaded model the active one (`path`: where it came from).
  std::shared_ptr<const LoadedModel> install(std::shared_ptr<const Advisor> advisor,
                                             const std::string& path);

  void setServingListener(ServingListener listener);

 private:
  Loader loader_;
  std::mutex loadMutex_;  // one reload at a time; readers never take it
  ServingListener listener_;
  std::atomic<std::shared_ptr<const LoadedModel>> current_;
};

std::string utcNowIso8601();

}  // namespace annulus::server
