/*
 * model.h -- what a model supplies to the shared FMI layer (instance.c, fmi2Functions.c,
 * fmi3Functions.c), which is compiled once per model against that model's config.h.
 *
 * A model folder holds:
 *   config.h     MODEL_IDENTIFIER and INSTANTIATION_TOKEN (strings, equal to those in
 *                FMI2.xml / FMI3.xml), the ValueReference enum ending in N_VARIABLES, with
 *                value reference 0 = VR_TIME (the independent variable, served by the shared
 *                layer), and the ModelData struct holding every variable of the model;
 *   model.c      model_variables[] and the four callbacks below;
 *   sources.txt  the C files to compile besides the shared layer (see tdcim_cosim/fmubuild.py).
 *
 * The shared layer does the FMI bookkeeping: call-sequence states, value reference lookup,
 * causality and type checks, refusing non-finite values and parameters out of range (by
 * the Range of each variable), time keeping and logging. The callbacks only hold equations.
 */
#ifndef MODEL_H
#define MODEL_H

#include <stddef.h>

#include "config.h"

typedef enum { CAUSALITY_INDEPENDENT, CAUSALITY_PARAMETER, CAUSALITY_INPUT, CAUSALITY_OUTPUT } Causality;

typedef enum { TYPE_FLOAT64, TYPE_INT32 } VariableType;

/* Values a parameter accepts besides being finite; checked when it is set. */
typedef enum { RANGE_ANY, RANGE_POSITIVE, RANGE_NONNEGATIVE, RANGE_AT_LEAST_ONE } Range;

typedef struct {
    const char *name;     /* as in the modelDescription, e.g. "tau[1]"; NULL: no such variable */
    VariableType type;
    Causality causality;
    Range range;
    size_t offset;        /* of the double (TYPE_FLOAT64) or int32_t (TYPE_INT32) in ModelData */
    size_t count;         /* FMI 3.0 array of this many doubles from offset; 0: a scalar */
} VariableInfo;

/* Indexed by value reference; the entry of VR_TIME has offset 0 and is not used. */
extern const VariableInfo model_variables[N_VARIABLES];

/* Entries of model_variables: name, range, and the field of ModelData holding the value. */
#define VAR_TIME {"time", TYPE_FLOAT64, CAUSALITY_INDEPENDENT, RANGE_ANY, 0}
#define VAR_PARAMETER(name, range, field) \
    {name, TYPE_FLOAT64, CAUSALITY_PARAMETER, range, offsetof(ModelData, field)}
/* An FMI 3.0 Float64 array parameter of n elements (a double field[n]), FMI 3.0 only. */
#define VAR_ARRAY_PARAMETER(name, range, field, n) \
    {name, TYPE_FLOAT64, CAUSALITY_PARAMETER, range, offsetof(ModelData, field), n}
#define VAR_INPUT(name, field) {name, TYPE_FLOAT64, CAUSALITY_INPUT, RANGE_ANY, offsetof(ModelData, field)}
#define VAR_OUTPUT(name, field) {name, TYPE_FLOAT64, CAUSALITY_OUTPUT, RANGE_ANY, offsetof(ModelData, field)}
#define VAR_INT32_OUTPUT(name, field) \
    {name, TYPE_INT32, CAUSALITY_OUTPUT, RANGE_ANY, offsetof(ModelData, field)}

/* Writes the start values of the modelDescription into d. */
void model_set_start_values(ModelData *d);

/* Checks what the per-variable ranges cannot express (e.g. an inertia made of several
 * parameters). Returns 0, or nonzero with a message naming the parameter in msg. */
int model_check_parameters(const ModelData *d, char *msg, size_t len);

/* Sets the state from the start parameters and computes the outputs at the start time
 * from the parameters and the inputs. Returns 0, or nonzero with a message in msg. */
int model_initialize(ModelData *d, char *msg, size_t len);

#ifdef MODEL_ENTER_INITIALIZATION
/* Optional, when config.h defines MODEL_ENTER_INITIALIZATION: called on entering
 * Initialization Mode (a model may reset values set before it, as some exporting tools do). */
void model_enter_initialization(ModelData *d);
#endif

/* Advances the state by h [s] with the inputs held and updates the outputs. Returns 0, or
 * nonzero with a message in msg; d is then unchanged. */
int model_do_step(ModelData *d, double h, char *msg, size_t len);

#ifdef MODEL_FEEDTHROUGH
/* A model whose config.h defines MODEL_FEEDTHROUGH has outputs that depend on its inputs at
 * the same instant (declared in the ModelStructure). In step mode the shared layer then
 * calls model_outputs when an output is read after an input was set, and before doStep
 * when inputs were set since; the outputs are those at the current time for the inputs
 * set. Returns 0, or nonzero with a message in msg. */
int model_outputs(ModelData *d, char *msg, size_t len);
#endif

#endif /* MODEL_H */
