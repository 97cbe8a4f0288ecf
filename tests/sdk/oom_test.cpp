// Allocation failure at the C API: the Nth allocation of the calling thread
// fails, for every N until a call succeeds. Each call must answer with a
// code (LUNGSTREAM_ERROR_OUT_OF_MEMORY, or success) and never let
// std::bad_alloc into C, which would end the host application.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>
#include <string>

#include "lungstream/sdk/lungstream_sdk.h"

namespace {

// Allocations left before the next one fails; negative: none fails. Only the
// test's own thread: the SDK's worker and Cyclone's threads allocate as usual.
thread_local long allocations_left = -1;

void* allocate(std::size_t size) {
  if (allocations_left == 0) {
    allocations_left = -1;
    throw std::bad_alloc();
  }
  if (allocations_left > 0) --allocations_left;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}

}  // namespace

void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {

std::string loopback_config() { return std::string("file://") + LUNGSTREAM_LOOPBACK_PROFILE; }

// Runs call with the Nth allocation failing, N = 0, 1, ... until it
// succeeds; every failure must be LUNGSTREAM_ERROR_OUT_OF_MEMORY.
template <class Call>
int failures_until_success(Call call) {
  for (long n = 0; n < 100000; ++n) {
    allocations_left = n;
    const lungstream_result r = call();
    allocations_left = -1;
    if (r == LUNGSTREAM_OK) return static_cast<int>(n);
    EXPECT_EQ(r, LUNGSTREAM_ERROR_OUT_OF_MEMORY)
        << "allocation " << n << ": " << lungstream_result_name(r) << ": " << lungstream_last_error();
    if (r != LUNGSTREAM_ERROR_OUT_OF_MEMORY) return -1;
    EXPECT_STREQ(lungstream_last_error(), "out of memory");
  }
  return -1;
}

TEST(OutOfMemory, CreatingAClientAnswersWithACodeAtEveryAllocation) {
  setenv("CYCLONEDDS_URI", loopback_config().c_str(), 1);
  lungstream_client_options o;
  lungstream_client_options_init(&o);
  o.stream_id = "lung";
  o.domain = 223;
  lungstream_client* client = nullptr;
  const int n = failures_until_success([&] { return lungstream_client_create(&o, &client); });
  EXPECT_GT(n, 5);  // it does allocate, so the loop tried something
  lungstream_client_destroy(client);
}

TEST(OutOfMemory, DiscoveryAndTheLogCallbackAnswerWithACode) {
  setenv("CYCLONEDDS_URI", loopback_config().c_str(), 1);
  lungstream_discovery_options o;
  lungstream_discovery_options_init(&o);
  o.domain = 224;
  o.wait_ms = 1;
  lungstream_stream_list* list = nullptr;
  EXPECT_GT(failures_until_success([&] { return lungstream_discover(&o, &list); }), 0);
  lungstream_stream_list_free(list);
  EXPECT_GT(failures_until_success([] {
              return lungstream_set_log_callback(
                  [](lungstream_log_level, const char*, void*) {}, nullptr, LUNGSTREAM_LOG_INFO);
            }),
            0);
  EXPECT_EQ(lungstream_set_log_callback(nullptr, nullptr, LUNGSTREAM_LOG_OFF), LUNGSTREAM_OK);
}

}  // namespace
