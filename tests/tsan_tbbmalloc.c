/* Stands in for libtbbmalloc.so.2 in the ThreadSanitizer run (scripts/test_sanitize.sh --thread).
 *
 * TBB allocates through libtbbmalloc when that library loads. libtbbmalloc is not built with
 * TSan, so when it hands a block one thread freed to another thread, TSan does not see the hand
 * over and reports the new owner's first writes (e.g. a tbb::enumerable_thread_specific element
 * being constructed) as a race with the old owner's. Preloaded under the same soname, this file
 * makes TBB's allocations plain malloc and free, which TSan intercepts. These four are the
 * symbols TBB looks up (oneTBB src/tbb/allocator.cpp, MallocLinkTable). */
#include <stdlib.h>

void *scalable_malloc(size_t size) { return malloc(size); }

void scalable_free(void *block) { free(block); }

void *scalable_aligned_malloc(size_t size, size_t alignment) {
  void *block = NULL;
  return posix_memalign(&block, alignment, size) == 0 ? block : NULL;
}

void scalable_aligned_free(void *block) { free(block); }
