// The durable job store and worker pool: idempotent submit, paging, cancel within 1 s, full
// queue, restart recovery (nothing lost), and clear errors for a corrupt or locked database.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "jobs/job_queue.hpp"
#include "jobs/job_store.hpp"

using namespace annulus::jobs;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {
std::string freshDb(const std::string& name) {
  const fs::path dir =
      fs::path(testing::TempDir()) / ("jobs-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return (dir / "jobs.db").string();
}

template <class Pred>
bool waitFor(Pred p, std::chrono::milliseconds limit = 5000ms) {
  const auto t0 = std::chrono::steady_clock::now();
  while (!p()) {
    if (std::chrono::steady_clock::now() - t0 > limit) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

// A stand-in solver: `steps` steps of 10 ms, polling cancellation every step like the real one.
JobRunner steppingRunner(int steps) {
  return [steps](const JobRecord& job, JobContext& ctx) {
    for (int i = 0; i < steps; ++i) {
      if (ctx.cancelled()) return JobOutcome{false, "", "cancelled"};
      std::this_thread::sleep_for(10ms);
      ctx.progress(double(i + 1) / steps, (steps - i - 1) * 0.01,
                   "{\"step\":" + std::to_string(i) + "}");
    }
    if (job.specJson == "fail") return JobOutcome{false, "", "solver diverged at t = 0.1 s"};
    return JobOutcome{true, "{\"friction_torque_Nm\":{\"mean\":12.5}}", ""};
  };
}
}  // namespace

TEST(JobStore, CreateGetListPageHistory) {
  JobStore store(freshDb("basic"));
  bool created = false;
  const JobRecord a = store.create("{\"a\":1}", "req-1", &created);
  EXPECT_TRUE(created);
  EXPECT_EQ(a.state, JobState::Queued);
  const JobRecord again = store.create("{\"a\":1}", "req-1", &created);
  EXPECT_FALSE(created);
  EXPECT_EQ(again.id, a.id);
  for (int i = 0; i < 5; ++i) store.create("{}", "", nullptr);
  std::string next;
  const auto page1 = store.list(std::nullopt, 4, "", &next);
  ASSERT_EQ(page1.size(), 4u);
  ASSERT_FALSE(next.empty());
  const auto page2 = store.list(std::nullopt, 4, next, &next);
  EXPECT_EQ(page2.size(), 2u);
  EXPECT_TRUE(next.empty());
  EXPECT_EQ(page2.back().id, a.id);  // newest first, so the first job is last
  EXPECT_EQ(store.count(JobState::Queued), 6);
  ASSERT_TRUE(store.markRunning(a.id));
  EXPECT_FALSE(store.markRunning(a.id));
  EXPECT_TRUE(store.finish(a.id, JobState::Succeeded, "{}", ""));
  const auto h = store.history(a.id);
  ASSERT_EQ(h.size(), 3u);
  EXPECT_EQ(h[0].state, JobState::Queued);
  EXPECT_EQ(h[1].state, JobState::Running);
  EXPECT_EQ(h[2].state, JobState::Succeeded);
  EXPECT_EQ(store.list(JobState::Succeeded, 10, "", nullptr).size(), 1u);
  EXPECT_THROW(store.list(std::nullopt, 10, "garbage", nullptr), std::invalid_argument);
}

TEST(JobQueue, RunsToCompletionWithProgressAndFailureMessage) {
  JobStore store(freshDb("run"));
  JobQueue q(store, steppingRunner(5), {});
  q.start();
  const JobRecord ok = q.submit("ok", "");
  const JobRecord bad = q.submit("fail", "");
  ASSERT_TRUE(waitFor([&] { return store.get(bad.id)->state == JobState::Failed; }));
  const JobRecord done = *store.get(ok.id);
  EXPECT_EQ(done.state, JobState::Succeeded);
  EXPECT_DOUBLE_EQ(done.progress, 1.0);
  EXPECT_NE(done.resultJson.find("friction_torque_Nm"), std::string::npos);
  EXPECT_EQ(done.attempts, 1);
  EXPECT_EQ(store.get(bad.id)->error, "solver diverged at t = 0.1 s");
}

TEST(JobQueue, CancelRunningJobWithinOneSecond) {
  JobStore store(freshDb("cancel"));
  JobQueue q(store, steppingRunner(100000), {});
  q.start();
  const JobRecord j = q.submit("long", "");
  ASSERT_TRUE(waitFor([&] { return store.get(j.id)->state == JobState::Running; }));
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(q.cancel(j.id));
  ASSERT_TRUE(waitFor([&] { return store.get(j.id)->state == JobState::Cancelled; }, 1000ms));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  EXPECT_FALSE(q.cancel(j.id));  // already terminal
}

TEST(JobQueue, FullQueueRefusesButIdempotentRetryIsAnswered) {
  JobStore store(freshDb("full"));
  QueueOptions o;
  o.capacity = 2;
  JobQueue q(store, steppingRunner(100000), o);  // not started: nothing drains the queue
  q.submit("a", "id-a");
  q.submit("b", "");
  EXPECT_THROW(q.submit("c", ""), QueueFull);
  bool created = true;
  const JobRecord again = q.submit("a", "id-a", &created);  // retry of a known request
  EXPECT_FALSE(created);
  // Cancel a queued job: immediate, and it frees a slot.
  EXPECT_TRUE(q.cancel(again.id));
  EXPECT_EQ(store.get(again.id)->state, JobState::Cancelled);
  EXPECT_NO_THROW(q.submit("c", ""));
}

TEST(JobQueue, ShutdownMidJobThenRestartCompletesIt) {
  const std::string db = freshDb("restart");
  std::string id;
  {
    JobStore store(db);
    JobQueue q(store, steppingRunner(100000), {});
    q.start();
    id = q.submit("long", "").id;
    q.submit("queued-behind", "");
    ASSERT_TRUE(waitFor([&] { return store.get(id)->state == JobState::Running; }));
    q.shutdown();  // like SIGTERM: the running job is interrupted, not failed
    EXPECT_EQ(store.get(id)->state, JobState::Running);
  }
  JobStore store(db);
  JobQueue q(store, steppingRunner(3), {});
  q.start();
  ASSERT_TRUE(waitFor([&] { return store.count(JobState::Succeeded) == 2; }));
  EXPECT_EQ(store.get(id)->state, JobState::Succeeded);
  EXPECT_EQ(store.get(id)->attempts, 2);
}

TEST(JobStore, KillNineMidJobLosesNothing) {
  const std::string db = freshDb("kill9");
  // A child process runs a job and is killed with SIGKILL mid-run; a pipe says when it is running.
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    close(fds[0]);
    JobStore store(db);
    const JobRecord j = store.create("long", "kill-test");
    store.create("second", "");
    store.markRunning(j.id);
    store.updateProgress(j.id, 0.4, 10.0, "{}");
    const char ready = 'r';
    if (write(fds[1], &ready, 1) != 1) _exit(3);
    for (;;) pause();
  }
  close(fds[1]);
  char c = 0;
  ASSERT_EQ(read(fds[0], &c, 1), 1);
  close(fds[0]);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  JobStore store(db);  // the flock died with the process
  const auto queued = store.recover();
  ASSERT_EQ(queued.size(), 2u);  // the interrupted job and the one behind it
  const auto j = store.findByRequestId("kill-test");
  ASSERT_TRUE(j.has_value());
  EXPECT_EQ(j->state, JobState::Queued);
  EXPECT_EQ(j->attempts, 1);
  EXPECT_EQ(store.history(j->id).back().message, "re-queued after restart (was running)");
}

TEST(JobStore, CorruptFileIsAClearError) {
  const std::string db = freshDb("corrupt");
  std::ofstream(db) << std::string(8192, 'x');
  try {
    JobStore store(db);
    FAIL() << "expected StoreError";
  } catch (const StoreError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(db), std::string::npos) << m;
    EXPECT_NE(m.find("corrupt"), std::string::npos) << m;
  }
}

TEST(JobStore, LockedByAnotherServerIsAClearError) {
  const std::string db = freshDb("locked");
  JobStore first(db);
  try {
    JobStore second(db);
    FAIL() << "expected StoreError";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("locked by another process"), std::string::npos)
        << e.what();
  }
}
