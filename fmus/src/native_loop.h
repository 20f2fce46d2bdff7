/*
 * native_loop.h -- the fixed-step master loop in compiled code (tdcim_cosim.master.native).
 *
 * The same algorithm, FMI calls and arithmetic as the Python loop of
 * tdcim_cosim/execution.py, on the same memory: the plan holds pointers to the buffers
 * the Python system already owns (the ctypes value arrays of the slaves' ports, the port
 * buffers, the recorder's table), so that a step is a sequence of FMI calls through the
 * function pointers of the loaded FMU binaries and copies between those buffers.
 *
 * At each communication point k (t_k = t0 + k L, one double multiply and add):
 *   1. reads: get every slave output, convert (value = scale * raw + offset);
 *   2. blocks in order: the reference (row k of the samples taken ahead), controllers,
 *      slaves with direct feedthrough (set their inputs, get their outputs at t_k);
 *   3. copies into the slave inputs;
 *   4. unless k is the last point, Gauss-Seidel upstream slaves: writes, doStep, reads,
 *      forwards (loop_break: iterate: the loop's slaves so, their FMU states kept, until
 *      the broken connections converge, then the other slaves' writes and doSteps);
 *   5. record the row at t_k, then check the divergence bounds on it;
 *   6. unless k is the last point: the other slaves' writes and doSteps.
 *
 * Python turns an outcome other than NATIVE_DONE into the exception the Python loop
 * raises (same message, same time).
 */
#ifndef NATIVE_LOOP_H
#define NATIVE_LOOP_H

#include <stddef.h>
#include <stdint.h>

#include "control_law.h"

enum { NATIVE_DONE = 0, NATIVE_DIVERGED = 1, NATIVE_CALL_FAILED = 2, NATIVE_NOT_CONVERGED = 3 };
enum { NATIVE_REAL = 0, NATIVE_INT32 = 1 };
enum { NATIVE_GET = 0, NATIVE_SET = 1, NATIVE_DO_STEP = 2, NATIVE_GET_STATE = 3,
       NATIVE_SET_STATE = 4 };
enum { NATIVE_TERMINATED = 100 }; /* as slave.TERMINATED: an FMI 3 doStep asked to stop */

/* Any function pointer: the FMI function, cast to its type at the call. */
typedef void (*NativeFunction)(void);

/* One get or set of a port: raw are the FMU-side values (doubles or int32), values the
 * master-side doubles (the same memory when there is no conversion and the type is real).
 * Get: values = raw * scale + offset; set: raw = (values - offset) * scale (scale is the
 * inverse scale then). scale == NULL: no conversion. */
typedef struct {
    NativeFunction function; /* fmi2GetReal, fmi3SetFloat64, ... of the FMU binary */
    void *component;
    const uint32_t *vr;
    size_t n;
    void *raw;
    double *values;
    const double *scale;
    const double *offset;
    int32_t kind;            /* NATIVE_REAL or NATIVE_INT32 */
    int32_t slave;           /* index into NativePlan.slaves */
    volatile int64_t *board; /* the call board's slot of the call in progress (or NULL) */
    int64_t code;            /* the call's code there (tdcim_cosim.master.calls) */
} NativePort;

typedef struct {
    int32_t fmi_version;     /* 2 or 3 */
    int32_t no_set_state;    /* FMI 3 doStep's noSetFMUStatePriorToCurrentPoint */
    NativeFunction do_step;  /* fmi2DoStep / fmi3DoStep */
    void *component;
    double time;             /* [s]: end of the last successful doStep (slave.time) */
    volatile int64_t *board; /* the call board: the call in progress (or NULL) ... */
    volatile double *board_time; /* ... and the slave's time [s] */
    int64_t step_code;       /* the code of its doStep */
    NativeFunction get_state; /* fmi2GetFMUstate / fmi3GetFMUState (loop_break: iterate) */
    NativeFunction set_state; /* fmi2SetFMUstate / fmi3SetFMUState */
    void **state;            /* the FMU state kept (Slave._state) */
    double saved_time;       /* [s]: time when it was kept */
} NativeSlave;

typedef struct {
    double *dst;
    const double *src;
    size_t n;
} NativeCopy;

/* A Gauss-Seidel upstream slave: [w0, w1) of writes, doStep, [r0, r1) of reads, then
 * [f0, f1) of copies (into the downstream inputs). */
typedef struct {
    int32_t slave, w0, w1, r0, r1, f0, f1, pad;
} NativeUpstream;

/* The reference block: rows of 3 n doubles (q_d, qd_d, qdd_d) for points k0 ...
 * k0 + n_rows - 1, copied into buffer. */
typedef struct {
    double *buffer;
    size_t width;
    const double *rows;
    int64_t k0;
    int64_t n_rows;
} NativeReference;

/* A built-in controller block: the law of control_law.h, sampled every 'every' steps,
 * its torque held in between. qd and qdd may be NULL (not measured). */
typedef struct {
    ControlLaw *law;
    const double *q_d, *qd_d, *qdd_d, *q, *qd, *qdd;
    double *tau;
    int64_t every;
    int64_t k;               /* the block's own step count (ControllerBlock._k) */
} NativeController;

/* A slave with direct feedthrough, evaluated with the blocks (FeedthroughEvaluation):
 * for i in [w0, w1) copy through_inputs[i] (its source into the port's values) and set
 * through_writes[i]; then get through_reads [r0, r1). Its doStep is among the others'. */
typedef struct {
    int32_t w0, w1, r0, r1;
} NativeFeedthrough;

typedef struct {
    int32_t type;            /* NATIVE_BLOCK_REFERENCE, _CONTROLLER or _FEEDTHROUGH */
    int32_t pad;
    void *block;
} NativeBlock;

enum { NATIVE_BLOCK_REFERENCE = 0, NATIVE_BLOCK_CONTROLLER = 1, NATIVE_BLOCK_FEEDTHROUGH = 2 };

typedef struct {
    const double *src;
    size_t n;
} NativeSource;

/* loop_break: iterate, a broken connection: used (the target input's values, as the step
 * used them) against new (its source, got by iteration reads [r0, r1) after the step). */
typedef struct {
    double *used;
    const double *new_value;
    size_t n;
    int32_t r0, r1;
} NativePair;

/* loop_break: iterate (System.iterated_step): at every step the FMU states of slaves
 * loop[] kept, then up to max_iterations times: the plan's upstream entries (the loop's
 * slaves), the pairs got and compared (max relative change |new - used| / (1 + |new|)),
 * used = new; converged (change <= tolerance): the once entries (writes of up_writes,
 * doStep) and on; else the states set back. */
typedef struct {
    const int32_t *loop;        int32_t n_loop;
    const NativeUpstream *once; int32_t n_once;
    const NativePair *pairs;    int32_t n_pairs;
    NativePort *reads;
    int32_t max_iterations;
    int32_t pad;
    double tolerance;
    int64_t steps;              /* steps iterated ... */
    int64_t iterations;         /* ... and their iterations in all */
} NativeIteration;

/* max |row[i]| < limit (single) or max |row[i] - row[j]| < limit (pair: j >= 0). */
typedef struct {
    int32_t i, j;
    double limit;
} NativeBound;

typedef struct {
    NativeSlave *slaves;
    NativePort *reads;        int32_t n_reads;
    NativeBlock *blocks;      int32_t n_blocks;
    NativePort *through_writes; /* the feedthrough slaves' input sets ... */
    NativeCopy *through_inputs; /* ... each after the copy of its source, same index */
    NativePort *through_reads;  /* their output gets */
    NativeCopy *copies;       int32_t n_copies;
    NativeUpstream *upstream; int32_t n_upstream;
    NativePort *up_writes;
    NativePort *up_reads;
    NativeCopy *forwards;
    NativePort *writes;       int32_t n_writes;
    int32_t *steps;           int32_t n_steps_slaves;
    /* recording: time[k] = t; row k of table = the sources one after the other */
    double *time;
    double *table;
    size_t width;
    NativeSource *sources;    int32_t n_sources;
    NativeBound *bounds;      int32_t n_bounds;
    double t0, step;          /* [s] */
    NativeIteration *iteration; /* loop_break: iterate, else NULL */
} NativePlan;

typedef struct {
    int32_t code;     /* NATIVE_DONE, NATIVE_DIVERGED, NATIVE_CALL_FAILED, _NOT_CONVERGED */
    int32_t which;    /* the bound broken, or the slave that failed */
    int32_t call;     /* NATIVE_GET, NATIVE_SET, NATIVE_DO_STEP, NATIVE_GET/SET_STATE */
    int32_t status;   /* the FMI status (or NATIVE_TERMINATED) */
    int64_t points;   /* communication points seen by every observer */
    int64_t recorded; /* rows recorded */
    int32_t list;     /* the failed port's list: 0 reads, 1 up_writes, 2 up_reads, 3 writes,
                         4 through_writes, 5 through_reads, 6 iteration reads */
    int32_t port;     /* its index in that list */
    double value;     /* the value that broke the bound, or the last relative change */
    double time;      /* t_k of the stop [s] */
} NativeOutcome;

/* Runs points k_begin ... k_end - 1 of a run of n_steps steps. */
void native_run(NativePlan *plan, int64_t k_begin, int64_t k_end, int64_t n_steps,
                NativeOutcome *out);

#endif
