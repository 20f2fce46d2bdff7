/* model.c -- FaultLink (test only): see config.h. */
#define _DEFAULT_SOURCE /* flock */
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <time.h>
#include <unistd.h>

#include "instance.h"

const VariableInfo model_variables[N_VARIABLES] = {
    [VR_TIME] = VAR_TIME,
    [VR_TAU] = VAR_INPUT("tau", tau),
    [VR_Q] = VAR_OUTPUT("q", q),
    [VR_QD] = VAR_OUTPUT("qd", qd),
    [VR_J] = VAR_PARAMETER("J", RANGE_POSITIVE, J),
    [VR_Q_START] = VAR_PARAMETER("q_start", RANGE_ANY, q_start),
    [VR_QD_START] = VAR_PARAMETER("qd_start", RANGE_ANY, qd_start),
    [VR_FAULT] = VAR_PARAMETER("fault", RANGE_NONNEGATIVE, fault),
    [VR_FAULT_AT] = VAR_PARAMETER("fault_at", RANGE_ANY, fault_at),
    [VR_FAULT_FROM] = VAR_PARAMETER("fault_from", RANGE_AT_LEAST_ONE, fault_from),
};

static int instances_in_process = 0;
static void *kept = NULL; /* the blocks of FAULT_MEMORY, a linked list */

/* The number of this instance: from the counter file if FAULTLINK_COUNTER names one. The
 * file is locked while it is read and written: the workers of a sweep count at once. */
static int next_instance_number(void)
{
    const char *path = getenv("FAULTLINK_COUNTER");
    char text[32] = {0};
    int fd, n = 0;
    ssize_t got;

    if (!path) return ++instances_in_process;
    fd = open(path, O_RDWR | O_CREAT, 0644);
    if (fd < 0) return 0;
    flock(fd, LOCK_EX);
    got = read(fd, text, sizeof text - 1);
    if (got <= 0 || sscanf(text, "%d", &n) != 1) n = 0;
    n += 1;
    snprintf(text, sizeof text, "%d\n", n);
    if (ftruncate(fd, 0) == 0 && lseek(fd, 0, SEEK_SET) == 0
        && write(fd, text, strlen(text)) < 0) n = 0;
    flock(fd, LOCK_UN);
    close(fd);
    return n;
}

void model_set_start_values(ModelData *d)
{
    d->J = 1.0;
    d->q_start = 0.0;
    d->qd_start = 0.0;
    d->fault = FAULT_NONE;
    d->fault_at = -1.0;
    d->fault_from = 1.0;
    d->tau = 0.0;
}

int model_check_parameters(const ModelData *d, char *msg, size_t len)
{
    if (d->fault > FAULT_MEMORY) {
        snprintf(msg, len, "fault = %g is not one of 0 ... %d", d->fault, FAULT_MEMORY);
        return 1;
    }
    return 0;
}

int model_initialize(ModelData *d, char *msg, size_t len)
{
    (void)msg;
    (void)len;
    d->q = d->q_start;
    d->qd = d->qd_start;
    d->t = 0.0;
    d->steps = 0;
    d->instance_number = next_instance_number();
    return 0;
}

static const ModelInstance *instance_of(const ModelData *d)
{
    return (const ModelInstance *)(const void *)((const char *)d - offsetof(ModelInstance, data));
}

static void misbehave(const ModelData *d)
{
    const struct timespec pause = {0, 10000000}; /* 10 ms */
    volatile int *nowhere = NULL;

    instance_log(instance_of(d), STATUS_WARNING, "FaultLink: fault %d at t = %g s (instance %d)",
                 (int)d->fault, d->t, d->instance_number);
    switch ((int)d->fault) {
    case FAULT_SEGFAULT:
        *nowhere = 1;
        break;
    case FAULT_EXIT:
        exit(3);
    case FAULT_ABORT:
        abort();
    case FAULT_HANG:
        for (;;) nanosleep(&pause, NULL);
    case FAULT_MEMORY: {
        char *block = malloc(16u << 20); /* 16 MB per step, touched, never freed */
        if (block) {
            memset(block, 1, 16u << 20);
            *(void **)(void *)block = kept; /* kept reachable: not optimised away */
            kept = block;
        }
        break;
    }
    default:
        break;
    }
}

int model_do_step(ModelData *d, double h, char *msg, size_t len)
{
    (void)msg;
    (void)len;
    if (d->fault != FAULT_NONE && d->fault_at >= 0.0 && d->t >= d->fault_at - 1e-3 * h &&
        d->instance_number >= (int)d->fault_from)
        misbehave(d);
    d->q += h * d->qd + 0.5 * h * h * d->tau / d->J;
    d->qd += h * d->tau / d->J;
    d->steps++;
    d->t = (double)d->steps * h;
    return 0;
}
