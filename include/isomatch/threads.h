// How many threads isomatch's parallel work may use in this process.
#ifndef ISOMATCH_THREADS_H
#define ISOMATCH_THREADS_H

namespace isomatch {

/**
 * \brief Caps the threads of isomatch's parallel work in this process at `limit` (0 lifts the
 * cap), until the next call.
 *
 * Every parallel stage takes all cores by default, which is right for one process per machine.
 * Several processes that each describe shapes on one machine (Dask worker processes, batch jobs
 * sharing a node) would then run cores x processes threads: each should take its share, e.g. the
 * threads of its Dask worker (isomatch.distributed does). The cap applies to the TBB work inside
 * the stages (TBB's max_allowed_parallelism) and to the default thread count (0 = all cores) of
 * the matching scans. Results never depend on it: every parallel stage gives the same bits for
 * every number of threads.
 */
void set_thread_limit(unsigned limit);

/// The cap of set_thread_limit(), 0 if none.
unsigned thread_limit();

/// The thread count that `threads` = 0 ("all cores") means: the cores, or the cap if lower.
unsigned all_cores();

}  // namespace isomatch

#endif  // ISOMATCH_THREADS_H
