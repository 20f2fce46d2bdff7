/*
 * native_loop.c -- the fixed-step master loop in compiled code; see native_loop.h.
 *
 * Every arithmetic operation is the one the Python loop does, in the same order and in
 * double precision (compiled without contraction into fused multiply-adds), so that a run
 * gives the same bits either way.
 */
#include <math.h>
#include <stdbool.h>
#include <string.h>

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"
#include "native_loop.h"

enum {
    LIST_READS = 0, LIST_UP_WRITES = 1, LIST_UP_READS = 2, LIST_WRITES = 3,
    LIST_THROUGH_WRITES = 4, LIST_THROUGH_READS = 5, LIST_ITERATION_READS = 6
};

static int failed(NativeOutcome *out, const NativePort *port, int call, int status, int list,
                  int index)
{
    out->code = NATIVE_CALL_FAILED;
    out->which = port ? port->slave : -1;
    out->call = call;
    out->status = status;
    out->list = list;
    out->port = index;
    return 0;
}

/* get: values = raw * scale + offset (OutputPort.read) */
static int get(const NativeSlave *slaves, const NativePort *p)
{
    int status;
    size_t i;

    if (p->board)
        *p->board = p->code; /* the call in progress, for a crash report */
    if (slaves[p->slave].fmi_version == 2) {
        if (p->kind == NATIVE_REAL)
            status = ((fmi2GetRealTYPE *)p->function)(p->component, p->vr, p->n, p->raw);
        else
            status = ((fmi2GetIntegerTYPE *)p->function)(p->component, p->vr, p->n, p->raw);
    } else if (p->kind == NATIVE_REAL) {
        status = ((fmi3GetFloat64TYPE *)p->function)(p->component, p->vr, p->n, p->raw, p->n);
    } else {
        status = ((fmi3GetInt32TYPE *)p->function)(p->component, p->vr, p->n, p->raw, p->n);
    }
    if (p->board)
        *p->board = 0;
    if (status > 1)
        return status;
    if (p->kind == NATIVE_REAL) {
        const double *raw = p->raw;
        if (p->scale)
            for (i = 0; i < p->n; i++) {
                double v = raw[i] * p->scale[i];
                p->values[i] = v + p->offset[i];
            }
        else if ((const void *)p->values != p->raw)
            memcpy(p->values, raw, p->n * sizeof(double));
    } else {
        const int32_t *raw = p->raw;
        for (i = 0; i < p->n; i++) {
            double v = (double)raw[i];
            if (p->scale) {
                v = v * p->scale[i];
                v = v + p->offset[i];
            }
            p->values[i] = v;
        }
    }
    return 0;
}

/* set: raw = (values - offset) * inverse scale (InputPort.write) */
static int set(const NativeSlave *slaves, const NativePort *p)
{
    size_t i;
    int status;

    if (p->scale) {
        double *raw = p->raw;
        for (i = 0; i < p->n; i++) {
            double v = p->values[i] - p->offset[i];
            raw[i] = v * p->scale[i];
        }
    }
    if (p->board)
        *p->board = p->code;
    if (slaves[p->slave].fmi_version == 2)
        status = ((fmi2SetRealTYPE *)p->function)(p->component, p->vr, p->n, p->raw);
    else
        status = ((fmi3SetFloat64TYPE *)p->function)(p->component, p->vr, p->n, p->raw,
                                                     p->n);
    if (p->board)
        *p->board = 0;
    return status;
}

/* doStep(t, h) (Slave.do_step); an FMI 3 request to terminate is NATIVE_TERMINATED */
static int do_step(NativeSlave *s, double t, double h)
{
    int status;

    if (s->board) {
        *s->board = s->step_code;
        *s->board_time = t;
    }
    if (s->fmi_version == 2) {
        status = ((fmi2DoStepTYPE *)s->do_step)(s->component, t, h, fmi2True);
    } else {
        fmi3Boolean event = fmi3False, terminate = fmi3False, early = fmi3False;
        fmi3Float64 last = 0.0;
        status = ((fmi3DoStepTYPE *)s->do_step)(s->component, t, h,
                                                s->no_set_state ? fmi3True : fmi3False,
                                                &event, &terminate, &early, &last);
        if (terminate && status <= 1)
            status = NATIVE_TERMINATED;
    }
    if (s->board)
        *s->board = 0;
    if (status <= 1) {
        s->time = t + h;
        if (s->board)
            *s->board_time = s->time;
    }
    return status;
}

static int get_all(NativeSlave *slaves, const NativePort *ports, int32_t from, int32_t to,
                   int list, NativeOutcome *out)
{
    int32_t i;
    for (i = from; i < to; i++) {
        int status = get(slaves, &ports[i]);
        if (status > 1)
            return failed(out, &ports[i], NATIVE_GET, status, list, i);
    }
    return 1;
}

static int set_all(NativeSlave *slaves, const NativePort *ports, int32_t from, int32_t to,
                   int list, NativeOutcome *out)
{
    int32_t i;
    for (i = from; i < to; i++) {
        int status = set(slaves, &ports[i]);
        if (status > 1)
            return failed(out, &ports[i], NATIVE_SET, status, list, i);
    }
    return 1;
}

static void copy_all(const NativeCopy *copies, int32_t from, int32_t to)
{
    int32_t i;
    for (i = from; i < to; i++)
        memmove(copies[i].dst, copies[i].src, copies[i].n * sizeof(double));
}

static void reference_step(NativeReference *r, int64_t k)
{
    memcpy(r->buffer, r->rows + (size_t)(k - r->k0) * r->width, r->width * sizeof(double));
}

/* ControllerBlock.do_step: the law every 'every' steps, tau held in between */
static void controller_step(NativeController *c)
{
    int64_t k = c->k++;
    if (k % c->every)
        return;
    control_law_torque(c->law, c->q_d, c->qd_d, c->qdd_d, c->q, c->qd, c->qdd, c->tau);
    control_law_commit(c->law);
}

/* A Gauss-Seidel upstream slave: writes, doStep, reads, forwards; 0 when a call failed */
static int upstream_step(NativePlan *p, const NativeUpstream *u, double t, double L,
                         NativeOutcome *out)
{
    int status;

    if (!set_all(p->slaves, p->up_writes, u->w0, u->w1, LIST_UP_WRITES, out))
        return 0;
    status = do_step(&p->slaves[u->slave], t, L);
    if (status > 1) {
        failed(out, NULL, NATIVE_DO_STEP, status, -1, -1);
        out->which = u->slave;
        return 0;
    }
    if (!get_all(p->slaves, p->up_reads, u->r0, u->r1, LIST_UP_READS, out))
        return 0;
    copy_all(p->forwards, u->f0, u->f1);
    return 1;
}

/* Slave.save_state (set = 0: time kept, the state got) or restore_state (set = 1: the
 * state set, then the time); 0 when the call failed */
static int state_call(NativeSlave *slaves, int32_t which, int set, NativeOutcome *out)
{
    NativeSlave *s = &slaves[which];
    int status;

    if (!set) {
        s->saved_time = s->time;
        status = s->fmi_version == 2
                     ? ((fmi2GetFMUstateTYPE *)s->get_state)(s->component, s->state)
                     : ((fmi3GetFMUStateTYPE *)s->get_state)(s->component, s->state);
    } else {
        status = s->fmi_version == 2
                     ? ((fmi2SetFMUstateTYPE *)s->set_state)(s->component, *s->state)
                     : ((fmi3SetFMUStateTYPE *)s->set_state)(s->component, *s->state);
    }
    if (status > 1) {
        failed(out, NULL, set ? NATIVE_SET_STATE : NATIVE_GET_STATE, status, -1, -1);
        out->which = which;
        return 0;
    }
    if (set)
        s->time = s->saved_time;
    return 1;
}

/* float(np.max(np.abs(new - used) / (1.0 + np.abs(new)))): NaN if any is NaN */
static double pair_change(const NativePair *q)
{
    double m = 0.0;
    size_t i;

    for (i = 0; i < q->n; i++) {
        double d = fabs(q->new_value[i] - q->used[i]);
        double x = d / (1.0 + fabs(q->new_value[i]));
        if (isnan(x))
            return x;
        if (i == 0 || x > m)
            m = x;
    }
    return m;
}

/* System.iterated_step: 0 when a call failed or the loop did not converge */
static int iterated_step(NativePlan *p, double t, double L, NativeOutcome *out)
{
    NativeIteration *it = p->iteration;
    double change = 0.0;
    int32_t n, i;

    for (i = 0; i < it->n_loop; i++)
        if (!state_call(p->slaves, it->loop[i], 0, out))
            return 0;
    for (n = 1; n <= it->max_iterations; n++) {
        for (i = 0; i < p->n_upstream; i++)
            if (!upstream_step(p, &p->upstream[i], t, L, out))
                return 0;
        change = 0.0;
        for (i = 0; i < it->n_pairs; i++) {
            const NativePair *q = &it->pairs[i];
            double m;
            if (!get_all(p->slaves, it->reads, q->r0, q->r1, LIST_ITERATION_READS, out))
                return 0;
            m = pair_change(q);
            if (m > change) /* max(change, m): a NaN m leaves change */
                change = m;
            memmove(q->used, q->new_value, q->n * sizeof(double));
        }
        if (change <= it->tolerance) {
            it->steps += 1;
            it->iterations += n;
            for (i = 0; i < it->n_once; i++)
                if (!upstream_step(p, &it->once[i], t, L, out))
                    return 0;
            return 1;
        }
        for (i = 0; i < it->n_loop; i++)
            if (!state_call(p->slaves, it->loop[i], 1, out))
                return 0;
    }
    out->code = NATIVE_NOT_CONVERGED;
    out->value = change;
    return 0;
}

/* FeedthroughEvaluation.evaluate: each input copied from its source and set, then the
 * outputs got; 0 when an FMI call failed */
static int feedthrough_step(const NativePlan *p, const NativeFeedthrough *f, NativeOutcome *out)
{
    int32_t i;
    for (i = f->w0; i < f->w1; i++) {
        copy_all(p->through_inputs, i, i + 1);
        if (!set_all(p->slaves, p->through_writes, i, i + 1, LIST_THROUGH_WRITES, out))
            return 0;
    }
    return get_all(p->slaves, p->through_reads, f->r0, f->r1, LIST_THROUGH_READS, out);
}

/* Recorder.observe then DivergenceGuard.observe; 0 when a bound is broken */
static int observe(const NativePlan *p, int64_t k, double t, NativeOutcome *out)
{
    double *row = p->table + (size_t)k * p->width;
    int32_t i;

    if (p->time)
        p->time[k] = t;
    for (i = 0; i < p->n_sources; i++) {
        memcpy(row, p->sources[i].src, p->sources[i].n * sizeof(double));
        row += p->sources[i].n;
    }
    out->recorded = k + 1;
    row = p->table + (size_t)k * p->width;
    for (i = 0; i < p->n_bounds; i++) {
        const NativeBound *b = &p->bounds[i];
        double x = b->j < 0 ? row[b->i] : row[b->i] - row[b->j];
        if (!(-b->limit < x && x < b->limit)) { /* NaN compares false: caught too */
            out->code = NATIVE_DIVERGED;
            out->which = i;
            out->value = fabs(x);
            return 0;
        }
    }
    return 1;
}

void native_run(NativePlan *p, int64_t k_begin, int64_t k_end, int64_t n_steps,
                NativeOutcome *out)
{
    const double L = p->step, t0 = p->t0;
    int64_t k;
    int32_t i;

    out->code = NATIVE_DONE;
    for (k = k_begin; k < k_end; k++) {
        const double t = t0 + (double)k * L;
        out->time = t;
        if (!get_all(p->slaves, p->reads, 0, p->n_reads, LIST_READS, out))
            return;
        for (i = 0; i < p->n_blocks; i++) {
            if (p->blocks[i].type == NATIVE_BLOCK_REFERENCE)
                reference_step(p->blocks[i].block, k);
            else if (p->blocks[i].type == NATIVE_BLOCK_CONTROLLER)
                controller_step(p->blocks[i].block);
            else if (!feedthrough_step(p, p->blocks[i].block, out))
                return;
        }
        copy_all(p->copies, 0, p->n_copies);
        if (k < n_steps) {
            if (p->iteration) {
                if (!iterated_step(p, t, L, out))
                    return;
            } else {
                for (i = 0; i < p->n_upstream; i++)
                    if (!upstream_step(p, &p->upstream[i], t, L, out))
                        return;
            }
        }
        if (!observe(p, k, t, out))
            return;
        out->points = k + 1;
        if (k == n_steps)
            return;
        if (!set_all(p->slaves, p->writes, 0, p->n_writes, LIST_WRITES, out))
            return;
        for (i = 0; i < p->n_steps_slaves; i++) {
            int status = do_step(&p->slaves[p->steps[i]], t, L);
            if (status > 1) {
                failed(out, NULL, NATIVE_DO_STEP, status, -1, -1);
                out->which = p->steps[i];
                return;
            }
        }
    }
}
