#include "serve/render_queue.h"

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "serve/http_message.h"
#include "serve/token.h"

namespace fluoray::serve {
namespace {

// Holds the queue's one worker inside a task until Release().
class Gate {
  public:
    void Wait() {
        std::unique_lock<std::mutex> l(m_);
        entered_ = true;
        cv_.notify_all();
        cv_.wait(l, [this] { return open_; });
    }
    void WaitEntered() {
        std::unique_lock<std::mutex> l(m_);
        cv_.wait(l, [this] { return entered_; });
    }
    void Release() {
        std::lock_guard<std::mutex> l(m_);
        open_ = true;
        cv_.notify_all();
    }

  private:
    std::mutex m_;
    std::condition_variable cv_;
    bool open_ = false, entered_ = false;
};

TEST(RenderQueue, NewestFrameOfAKeyReplacesTheWaitingOnes) {
    RenderQueue q(16);
    Gate gate;
    auto blocker = q.Submit("other", [&] { gate.Wait(); });
    gate.WaitEntered();
    std::vector<int> ran;
    std::mutex m;
    std::vector<std::future<bool>> frames;
    for (int i = 0; i < 5; ++i)
        frames.push_back(q.Submit(
            "view",
            [&, i] {
                std::lock_guard<std::mutex> l(m);
                ran.push_back(i);
            },
            true));
    auto still = q.Submit("view", [&] {
        std::lock_guard<std::mutex> l(m);
        ran.push_back(100);
    });  // not latest-only: never dropped
    gate.Release();
    for (int i = 0; i < 4; ++i) EXPECT_FALSE(frames[size_t(i)].get()) << i;
    EXPECT_TRUE(frames[4].get());
    EXPECT_TRUE(still.get());
    EXPECT_TRUE(blocker.get());
    EXPECT_EQ(ran, (std::vector<int>{4, 100}));
    EXPECT_EQ(q.Stats().superseded, 4u);
}

TEST(RenderQueue, KeysTakeTurns) {
    RenderQueue q(64);
    Gate gate;
    auto blocker = q.Submit("gate", [&] { gate.Wait(); });
    gate.WaitEntered();
    std::string order;
    std::vector<std::future<bool>> all;
    for (int i = 0; i < 3; ++i) all.push_back(q.Submit("a", [&] { order += 'a'; }));
    for (int i = 0; i < 3; ++i) all.push_back(q.Submit("b", [&] { order += 'b'; }));
    all.push_back(q.Submit("c", [&] { order += 'c'; }));
    gate.Release();
    for (auto &f : all) EXPECT_TRUE(f.get());
    EXPECT_EQ(order, "abcabab");
}

TEST(RenderQueue, RefusesBeyondItsCapacityAndDeliversExceptions) {
    RenderQueue q(2);
    Gate gate;
    auto blocker = q.Submit("g", [&] { gate.Wait(); });
    gate.WaitEntered();
    auto a = q.Submit("a", [] { throw std::runtime_error("boom"); });
    auto b = q.Submit("b", [] {});
    try {
        q.Submit("c", [] {});
        FAIL() << "expected a refusal";
    } catch (const ApiError &e) {
        EXPECT_EQ(e.Status(), 503);
    }
    EXPECT_EQ(q.Stats().refused, 1u);
    gate.Release();
    EXPECT_THROW(a.get(), std::runtime_error);
    EXPECT_TRUE(b.get());
}

TEST(RenderQueue, CancelDropsAKeysWaitingTasks) {
    RenderQueue q(8);
    Gate gate;
    auto blocker = q.Submit("g", [&] { gate.Wait(); });
    gate.WaitEntered();
    std::atomic<int> ran{0};
    auto a = q.Submit("job", [&] { ++ran; });
    auto b = q.Submit("job", [&] { ++ran; });
    q.Cancel("job");
    gate.Release();
    EXPECT_FALSE(a.get());
    EXPECT_FALSE(b.get());
    EXPECT_EQ(ran.load(), 0);
}

TEST(Token, GeneratedTokensDifferAndCompareExactly) {
    std::string a = GenerateToken(), b = GenerateToken();
    EXPECT_EQ(a.size(), 64u);
    EXPECT_NE(a, b);
    EXPECT_TRUE(TokensEqual(a, a));
    EXPECT_FALSE(TokensEqual(a, b));
    EXPECT_FALSE(TokensEqual(a, a.substr(0, 63)));
    EXPECT_FALSE(TokensEqual(a, a + "0"));
    EXPECT_FALSE(TokensEqual(a, ""));
    EXPECT_FALSE(TokensEqual("", ""));  // an empty expected token never matches
}

}  // namespace
}  // namespace fluoray::serve
