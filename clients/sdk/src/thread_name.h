// Names the calling thread, so a debugger or `top -H` in the host
// application shows which threads are the SDK's.
#pragma once

#include <pthread.h>

namespace lungstream::sdk {

// Linux keeps at most 15 characters.
inline void name_this_thread(const char* name) { pthread_setname_np(pthread_self(), name); }

}  // namespace lungstream::sdk
