#pragma once
#include <atomic>
#include <filesystem>
// annulus.v1.RecomputationService (proto/annulus/v1/recomputation.proto) on this server.
#include <memory>
#include <optional>

#include "annulus/scenario/scenario.hpp"
#include "annulus/v1/recomputation.grpc.pb.h"
#include "jobs/job_queue.hpp"
#include "jobs/job_store.hpp"
#include "server/metrics.hpp"
#include "server/model_store.hpp"
#include "server/server.hpp"

namespace annulus::server {

class ClientLimiter;
class WatchHub;

struct SlurmJobFiles;  // where a recomputation's Slurm job keeps its files

class RecomputationServiceImpl final : public v1::RecomputationService::CallbackService {
 public:
  // Opens (or creates) the job store under the data directory and starts the workers; queued
  // and interrupted jobs from a previous run are picked up again. Throws jobs::StoreError.
  RecomputationServiceImpl(const ServerConfig& config, ModelStore& models, Metrics& metrics,
                           ClientLimiter& limiter);
  ~RecomputationServiceImpl() override;
  // Ends the watches (UNAVAILABLE) and stops the workers. Idempotent.
  void shutdown();
  // The dashboard's list (GET /api/recomputations on the metrics port, docs/service.md): the
  // running jobs with their progress, ETA and where they resumed, and the queued ones.
  std::string dashboardJson() const;

  grpc::ServerUnaryReactor* SubmitRecomputation(grpc::CallbackServerContext* ctx,
                                                const v1::SubmitRecomputationRequest* req,
                                                v1::Recomputation* resp) override;
  grpc::ServerUnaryReactor* GetRecomputation(grpc::CallbackServerContext* ctx,
                                             const v1::GetRecomputationRequest* req,
                                             v1::Recomputation* resp) override;
  grpc::ServerUnaryReactor* ListRecomputations(grpc::CallbackServerContext* ctx,
                                               const v1::ListRecomputationsRequest* req,
                                               v1::ListRecomputationsResponse* resp) override;
  grpc::ServerUnaryReactor* CancelRecomputation(grpc::CallbackServerContext* ctx,
                                                const v1::CancelRecomputationRequest* req,
                                                v1::Recomputation* resp) override;
  grpc::ServerWriteReactor<v1::Recomputation>* WatchRecomputation(
      grpc::CallbackServerContext* ctx, const v1::WatchRecomputationRequest* req) override;

 private:
  grpc::Status authorize(const grpc::CallbackServerContext& ctx, bool mutating) const;
  jobs::JobOutcome run(const jobs::JobRecord& job, jobs::JobContext& ctx);
  // The run as a Slurm job (sbatch of `annulus simulate`); re-attaches to a job still alive
  // after a server restart. Returns the summary.json text; throws with the job's error output.
  // The in-process run, checkpointed into localRunDir(job id) and resumed from there.
  std::string runLocally(const jobs::JobRecord& job, jobs::JobContext& ctx, const Scenario& s,
                         const std::string& fluidModel);
  std::filesystem::path localRunDir(const std::string& id) const;
  // The Slurm job of `job`: the one recorded in its directory when it is still queued or running
  // (or finished with a summary), else a new submission.
  std::string attachOrSubmitSlurmJob(const jobs::JobRecord& job, const SlurmJobFiles& f,
                                     const std::string& fidelity, const std::string& fluidModel,
                                     int tasks);
  std::string runOnSlurm(const jobs::JobRecord& job, jobs::JobContext& ctx,
                         const std::string& fidelity, const std::string& fluidModel, int tasks);
  std::optional<jobs::JobRecord> find(const std::string& name, grpc::Status& status) const;
  void refreshGauges();
  const ServerConfig& config_;
  std::atomic<bool> stopping_{false};  // shutting down: an interrupted run keeps its checkpoints
  ModelStore& models_;
  Metrics& metrics_;
  ClientLimiter& limiter_;
  std::unique_ptr<jobs::JobStore> store_;
  std::unique_ptr<WatchHub> watches_;
  std::unique_ptr<jobs::JobQueue> queue_;
  std::unique_ptr<jobs::SlurmClient> slurm_;  // executor slurm
};

}  // namespace annulus::server
