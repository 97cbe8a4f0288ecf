/* The C API from C: the header compiles as C99 and the shared library links
 * and answers bad arguments with codes, not crashes. */
#include <stdio.h>
#include <string.h>

#include "lungstream/sdk/lungstream_sdk.h"

int main(void) {
  char error[128] = {0};
  lungstream_stats stats;
  lungstream_frame* frame = NULL;
  lungstream_frame_info info;
  if (lungstream_client_create(NULL, NULL, error, sizeof error) != LUNGSTREAM_EINVAL ||
      strlen(error) == 0) {
    fprintf(stderr, "create(NULL, NULL) did not refuse\n");
    return 1;
  }
  if (lungstream_client_stats(NULL, &stats) != LUNGSTREAM_EINVAL ||
      lungstream_client_acquire_latest(NULL, 0, &frame, &info) != LUNGSTREAM_EINVAL) {
    fprintf(stderr, "NULL client accepted\n");
    return 1;
  }
  lungstream_client_destroy(NULL);
  lungstream_frame_release(NULL);
  printf("C API: %s\n", error);
  return 0;
}
