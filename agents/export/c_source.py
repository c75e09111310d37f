"""The ``--format c`` export: one self-contained C99 source and its header.

:func:`c_sources` writes ``NAME.h`` and ``NAME.c`` (``NAME`` defaults to ``fg_policy``) for a
:class:`~.policy.PolicySpec`. The code allocates nothing (the weights are ``static const``
arrays, the activations live on the stack, the frame stack in the caller's state struct),
needs nothing beyond ``<math.h>`` and ``<string.h>`` (link with ``-lm``), and computes in
``double`` unless ``NAME_FLOAT32`` is defined (upper case, e.g. ``-DFG_POLICY_FLOAT32``): one
file, two variants. The API, for ``NAME = fg_policy``::

    fg_policy_state st;
    fg_policy_init(&st);                       /* the run's scales, the default safe command, reset */
    fg_policy_reset(&st);                      /* at the start of each run: the frame stack zeroed */
    int flags = fg_policy_step(&st, obs, &u);  /* obs[FG_POLICY_N_OBS] readings in SI units */

One step is the semantics of :mod:`.runner` (the NumPy runner is its reference): readings
scaled and clipped, the run's normalization, the frame stack, the MLP, the action clipped to
[-1, 1], mapped to volts or newtons and saturated to the command range; a NaN or infinite
reading (or a frequency <= 0) gives the safe command and ``FG_POLICY_FAULT``. Do not compile
with ``-ffast-math`` (it drops the ``isfinite`` checks of the fault answer).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...envs.spaces import FREQUENCY_REF, OBS_BOUND
from .policy import READING_DESCRIPTIONS, PolicySpec

_ACT_CODE = {"identity": 0, "tanh": 1, "relu": 2, "elu": 3, "leaky_relu": 4, "sigmoid": 5}


def _num(x: float) -> str:
    """A C literal of the double ``x`` that reads back to the same double (and to the nearest
    float in the float32 variant: the float32 weights are exact there)."""
    text = repr(float(x))
    if "inf" in text or "nan" in text:
        raise ValueError(f"cannot write the non-finite number {x!r} into C source")
    return text if any(c in text for c in ".e") else text + ".0"


def _array(name: str, values: Any, prefix: str) -> str:
    flat = [_num(v) for v in np.asarray(values, dtype=np.float64).reshape(-1).tolist()]
    rows = [", ".join(flat[i : i + 6]) for i in range(0, len(flat), 6)]
    body = ",\n    ".join(rows)
    return f"static const {prefix}_real {name}[{len(flat)}] = {{\n    {body}\n}};\n"


def _comment(text: str) -> str:
    return text.replace("*/", "* /")


def provenance_lines(spec: PolicySpec) -> list[str]:
    """The provenance of ``spec`` as ``key: value`` lines (JSON values)."""
    return [f"{k}: {json.dumps(v, sort_keys=True, default=str)}" for k, v in spec.metadata.items()]


def header_comment(spec: PolicySpec, name: str) -> str:
    lines = [
        f"{name}: a trained frictiongym policy exported to C99 (frictiongym export --format c).",
        "",
        "Provenance:",
        *("  " + line for line in provenance_lines(spec)),
        "",
        f"Inputs obs[{spec.n_obs}] (SI units), in this order:",
        *(
            f"  [{i}] {n} ({u}): {READING_DESCRIPTIONS[n]}"
            for i, (n, u) in enumerate(zip(spec.names, spec.units, strict=True))
        ),
        f"Output: the command in {spec.command_unit}, in [{spec.u_min:g}, {spec.u_max:g}]"
        f" ({'piezo stack voltage' if spec.command_unit == 'V' else 'normal force of the ideal actuator'}).",
        f"Network ({spec.kind}): {spec.frame_stack} stacked frame(s) of {spec.n_obs} -> "
        + (f"LSTM({spec.lstm.hidden}) -> " if spec.lstm is not None else "")
        + f"{spec.net_arch} "
        f"({spec.layers[0].activation}) -> 1; {spec.parameter_count()} parameters, about {spec.flops()} flops per step.",
        f"Observation range: {spec.obs_range}"
        + (" (call set_reference with the tone's X_ref and omega)." if spec.obs_range == "adaptive" else "."),
        f"Fault answer: a non-finite reading (or a frequency <= 0) gives the safe command "
        f"({spec.safe_command:g} {spec.command_unit} unless changed) and the FAULT flag; the frame stack "
        "and the LSTM state are kept.",
    ]
    return "/*\n" + "\n".join(_comment((" * " + line).rstrip()) for line in lines) + "\n */\n"


def c_sources(spec: PolicySpec, name: str = "fg_policy") -> dict[str, str]:
    """``{"NAME.h": ..., "NAME.c": ...}`` for ``spec`` (``name`` a C identifier)."""
    if not name.isidentifier() or not name.isascii():
        raise ValueError(f"the C name must be a C identifier, got {name!r}")
    return {f"{name}.h": _c_header(spec, name), f"{name}.c": _c_source(spec, name)}


def _c_header(spec: PolicySpec, name: str) -> str:
    """``NAME.h``: the sizes, the flags, the state struct and the API."""
    up = name.upper()
    n = spec.n_obs
    k = spec.frame_stack
    n_in = n * k
    hidden = 0 if spec.lstm is None else spec.lstm.hidden
    lstm_fields = (
        f"    {name}_real h[{up}_N_HIDDEN];      /* LSTM output, zeros at reset */\n"
        f"    {name}_real c[{up}_N_HIDDEN];      /* LSTM cell state, zeros at reset */\n"
        if hidden
        else ""
    )
    return f"""{header_comment(spec, name)}
#ifndef {up}_H
#define {up}_H

#ifdef {up}_FLOAT32
typedef float {name}_real;
#else
typedef double {name}_real;
#endif

/* readings per step, frames stacked, inputs of the network */
#define {up}_N_OBS {n}
#define {up}_N_STACK {k}
#define {up}_N_INPUT {n_in}
#define {up}_N_HIDDEN {hidden}   /* LSTM state size (0: a feed-forward policy) */
/* flags returned by {name}_step (a bit set) */
#define {up}_FAULT 1      /* a reading was NaN or infinite: the command is the safe command */
#define {up}_CLIPPED 2    /* a scaled reading was outside +-{OBS_BOUND:g} and was clipped */
#define {up}_SATURATED 4  /* the network's action was outside [-1, 1] and was clipped */

typedef struct {{
    {name}_real scale[{up}_N_OBS];     /* divisor of each reading (SI units per scaled unit) */
    {name}_real stack[{up}_N_INPUT];   /* the last {k} normalized frame(s), oldest first */
{lstm_fields}
    {name}_real safe_command;          /* command of a faulty step ({spec.command_unit}) */
    {name}_real action;                /* last normalized action in [-1, 1] */
    int flags;                         /* last step's flags */
    unsigned long steps;               /* steps since reset */
}} {name}_state;

/* the run's scales and default safe command, then {name}_reset */
void {name}_init({name}_state *s);
/* a new run: the frame stack zeroed (as at the env's reset) */
void {name}_reset({name}_state *s);
/* obs_range=adaptive: x, v, a divided by x_ref (m), omega*x_ref, omega^2*x_ref (omega in rad/s);
   returns 0, or -1 (nothing changed) for a fixed-range policy or a non-positive argument */
int {name}_set_reference({name}_state *s, {name}_real x_ref, {name}_real omega);
/* the command of a faulty step; returns 0, or -1 (nothing changed) outside the command range */
int {name}_set_safe_command({name}_state *s, {name}_real command);
/* one control step: the readings obs (SI units) to the command (V or N); returns the flags */
int {name}_step({name}_state *s, const {name}_real obs[{up}_N_OBS], {name}_real *command);
/* sizeof({name}_state), for foreign-function callers */
unsigned long {name}_state_size(void);
/* the last normalized action (for checks) */
{name}_real {name}_last_action(const {name}_state *s);

#endif /* {up}_H */
"""


@dataclass(frozen=True)
class _LstmCode:
    """The C pieces of the recurrent layer (all empty, and the network's input ``x``, without one)."""

    weights: str = ""  # its static const arrays
    first: str = "x"  # the first dense layer's input
    code: str = ""  # the gates, into hn, cn
    locals: str = ""  # the step's declarations of hn, cn, j
    commit: str = ""  # hn, cn into the state once the step is sound


def _lstm_code(spec: PolicySpec, name: str) -> _LstmCode:
    """The C of ``spec.lstm`` (torch's gate order i, f, g, o), or nothing for a feed-forward policy."""
    if spec.lstm is None:
        return _LstmCode()
    up = name.upper()
    hidden = spec.lstm.hidden
    weights = (
        _array(f"{name}_lstm_wih", spec.lstm.weight_ih, name)
        + _array(f"{name}_lstm_whh", spec.lstm.weight_hh, name)
        + _array(f"{name}_lstm_b", spec.lstm.bias_ih + spec.lstm.bias_hh, name)
    )
    first = "hn"
    lstm_code = f"""    /* the LSTM (torch's gates i, f, g, o): its new state in hn, cn, kept only if the step is sound */
    for (j = 0; j < {up}_N_HIDDEN; ++j) {{
        {name}_real gi = {name}_lstm_b[j], gf = {name}_lstm_b[{hidden} + j];
        {name}_real gg = {name}_lstm_b[{2 * hidden} + j], go = {name}_lstm_b[{3 * hidden} + j];
        for (i = 0; i < {up}_N_INPUT; ++i) {{
            gi += {name}_lstm_wih[(long)j * {up}_N_INPUT + i] * x[i];
            gf += {name}_lstm_wih[(long)({hidden} + j) * {up}_N_INPUT + i] * x[i];
            gg += {name}_lstm_wih[(long)({2 * hidden} + j) * {up}_N_INPUT + i] * x[i];
            go += {name}_lstm_wih[(long)({3 * hidden} + j) * {up}_N_INPUT + i] * x[i];
        }}
        for (i = 0; i < {up}_N_HIDDEN; ++i) {{
            gi += {name}_lstm_whh[(long)j * {up}_N_HIDDEN + i] * s->h[i];
            gf += {name}_lstm_whh[(long)({hidden} + j) * {up}_N_HIDDEN + i] * s->h[i];
            gg += {name}_lstm_whh[(long)({2 * hidden} + j) * {up}_N_HIDDEN + i] * s->h[i];
            go += {name}_lstm_whh[(long)({3 * hidden} + j) * {up}_N_HIDDEN + i] * s->h[i];
        }}
        cn[j] = 1 / (1 + R_EXP(-gf)) * s->c[j] + 1 / (1 + R_EXP(-gi)) * R_TANH(gg);
        hn[j] = 1 / (1 + R_EXP(-go)) * R_TANH(cn[j]);
    }}
"""
    lstm_locals = f"    {name}_real hn[{up}_N_HIDDEN], cn[{up}_N_HIDDEN];\n    int j;\n"
    lstm_commit = "    memcpy(s->h, hn, sizeof(hn));\n    memcpy(s->c, cn, sizeof(cn));\n"
    return _LstmCode(weights, first, lstm_code, lstm_locals, lstm_commit)


def _c_source(spec: PolicySpec, name: str) -> str:
    """``NAME.c``: the weights and constants, the dense layer, the setup functions and the step."""
    up = name.upper()
    lstm = _lstm_code(spec, name)
    weights = "".join(
        _array(f"{name}_w{i}", d.weight.T, name) + _array(f"{name}_b{i}", d.bias, name)
        for i, d in enumerate(spec.layers)
    )
    weights += lstm.weights
    consts = (
        _array(f"{name}_scale0", spec.scale, name)
        + _array(f"{name}_mean", spec.obs_mean, name)
        + _array(f"{name}_std", spec.obs_std, name)
    )
    bound = _num(OBS_BOUND)
    adaptive = 1 if spec.obs_range == "adaptive" else 0
    prelude = f"""{header_comment(spec, name)}
#include <math.h>
#include <string.h>

#include "{name}.h"

#ifdef {up}_FLOAT32
#define R_LOG logf
#define R_TANH tanhf
#define R_EXP expf
#define R_EXPM1 expm1f
#else
#define R_LOG log
#define R_TANH tanh
#define R_EXP exp
#define R_EXPM1 expm1
#endif

{weights}
{consts}
#define {up}_BOUND (({name}_real){bound})
#define {up}_U_MIN (({name}_real){_num(spec.u_min)})
#define {up}_U_MAX (({name}_real){_num(spec.u_max)})
#define {up}_ADAPTIVE {adaptive}

"""
    return prelude + _c_runtime(spec, name) + _c_step(spec, name, lstm)


def _c_runtime(spec: PolicySpec, name: str) -> str:
    """The dense layer and the functions around the step: reset, init, the setters, the fault answer."""
    up = name.upper()
    hidden = 0 if spec.lstm is None else spec.lstm.hidden
    lstm_reset = "    memset(s->h, 0, sizeof s->h);\n    memset(s->c, 0, sizeof s->c);\n" if hidden else ""
    return f"""/* y = act(W x + b) with W stored transposed, wt[i * n_out + o] = W[o][i]: the inner loop runs over
   the outputs (contiguous, independent sums the compiler can vectorize), each output summed over
   the inputs in order; act: 0 identity, 1 tanh, 2 relu, 3 elu, 4 leaky relu, 5 sigmoid */
static void {name}_dense(const {name}_real *wt, const {name}_real *b, const {name}_real *x, {name}_real *y,
                         int n_out, int n_in, int act, {name}_real alpha)
{{
    int o, i;
    for (o = 0; o < n_out; ++o) y[o] = b[o];
    for (i = 0; i < n_in; ++i) {{
        const {name}_real xi = x[i], *col = wt + (long)i * n_out;
        for (o = 0; o < n_out; ++o) y[o] += col[o] * xi;
    }}
    for (o = 0; o < n_out; ++o) {{
        {name}_real v = y[o];
        switch (act) {{
        case 1: v = R_TANH(v); break;
        case 2: v = v > 0 ? v : 0; break;
        case 3: v = v > 0 ? v : alpha * R_EXPM1(v); break;
        case 4: v = v >= 0 ? v : alpha * v; break;
        case 5: v = 1 / (1 + R_EXP(-v)); break;
        default: break;
        }}
        y[o] = v;
    }}
}}

void {name}_reset({name}_state *s)
{{
    memset(s->stack, 0, sizeof s->stack);
{lstm_reset}    s->action = 0;
    s->flags = 0;
    s->steps = 0;
}}

void {name}_init({name}_state *s)
{{
    int i;
    for (i = 0; i < {up}_N_OBS; ++i) s->scale[i] = {name}_scale0[i];
    s->safe_command = ({name}_real){_num(spec.safe_command)};
    {name}_reset(s);
}}

int {name}_set_reference({name}_state *s, {name}_real x_ref, {name}_real omega)
{{
    if (!{up}_ADAPTIVE || !(x_ref > 0) || !(omega > 0) || !isfinite(x_ref) || !isfinite(omega * omega * x_ref)) return -1;
    s->scale[0] = x_ref;
    s->scale[1] = omega * x_ref;
    s->scale[2] = omega * omega * x_ref;
    return 0;
}}

int {name}_set_safe_command({name}_state *s, {name}_real command)
{{
    if (!(command >= {up}_U_MIN && command <= {up}_U_MAX)) return -1;
    s->safe_command = command;
    return 0;
}}

unsigned long {name}_state_size(void) {{ return (unsigned long)sizeof({name}_state); }}

{name}_real {name}_last_action(const {name}_state *s) {{ return s->action; }}

static int {name}_fault({name}_state *s, {name}_real *command)
{{
    *command = s->safe_command;
    s->action = 2 * (s->safe_command - {up}_U_MIN) / ({up}_U_MAX - {up}_U_MIN) - 1;
    s->flags = {up}_FAULT;
    s->steps += 1;
    return {up}_FAULT;
}}

"""


def _c_step(spec: PolicySpec, name: str, lstm: _LstmCode) -> str:
    """``NAME_step``: readings to the command, with the fault, clip and saturation flags."""
    up = name.upper()
    widths = [int(d.weight.shape[0]) for d in spec.layers]
    freq = [i for i, is_log in enumerate(spec.log_entry) if is_log]
    buffers = "\n".join(f"    {name}_real h{i}[{w}];" for i, w in enumerate(widths))
    calls = []
    src = "FIRST"
    for i, d in enumerate(spec.layers):
        out_w, in_w = d.weight.shape
        calls.append(
            f"    {name}_dense({name}_w{i}, {name}_b{i}, {src}, h{i}, {out_w}, {in_w}, "
            f"{_ACT_CODE[d.activation]}, ({name}_real){_num(d.alpha)});"
        )
        src = f"h{i}"
    last = f"h{len(spec.layers) - 1}[0]"
    log_code = (
        "".join(f"        if (i == {i}) r = R_LOG(r / ({name}_real){_num(FREQUENCY_REF)});\n" for i in freq)
        if freq
        else ""
    )
    clip_code = (
        f"        if (v > ({name}_real){_num(spec.obs_clip)}) v = ({name}_real){_num(spec.obs_clip)};\n"
        f"        else if (v < -({name}_real){_num(spec.obs_clip)}) v = -({name}_real){_num(spec.obs_clip)};\n"
        if spec.obs_clip is not None
        else ""
    )
    first, lstm_code, lstm_locals, lstm_commit = lstm.first, lstm.code, lstm.locals, lstm.commit
    return f"""int {name}_step({name}_state *s, const {name}_real obs[{up}_N_OBS], {name}_real *command)
{{
    {name}_real x[{up}_N_INPUT];
{buffers}
    {name}_real a, u;
{lstm_locals}    int i, flags = 0;
    /* the stacked input: the older frames, then this step's */
    if ({up}_N_STACK > 1) memcpy(x, s->stack + {up}_N_OBS, sizeof(x) - {up}_N_OBS * sizeof(x[0]));
    for (i = 0; i < {up}_N_OBS; ++i) {{
        {name}_real r = obs[i], v;
{log_code}        v = r / s->scale[i];
        if (!isfinite(v)) return {name}_fault(s, command);
        if (v > {up}_BOUND) {{ v = {up}_BOUND; flags |= {up}_CLIPPED; }}
        else if (v < -{up}_BOUND) {{ v = -{up}_BOUND; flags |= {up}_CLIPPED; }}
        v = (v - {name}_mean[i]) / {name}_std[i];
{clip_code}        x[{up}_N_INPUT - {up}_N_OBS + i] = v;
    }}
{lstm_code}{chr(10).join(calls).replace("FIRST", first)}
    a = {last};
    if (!isfinite(a)) return {name}_fault(s, command);
    if (a > 1) {{ a = 1; flags |= {up}_SATURATED; }}
    else if (a < -1) {{ a = -1; flags |= {up}_SATURATED; }}
    u = {up}_U_MIN + ({name}_real)0.5 * (a + 1) * ({up}_U_MAX - {up}_U_MIN);
    if (u > {up}_U_MAX) u = {up}_U_MAX;
    if (u < {up}_U_MIN) u = {up}_U_MIN;
    memcpy(s->stack, x, sizeof(x));
{lstm_commit}    s->action = a;
    s->flags = flags;
    s->steps += 1;
    *command = u;
    return flags;
}}
"""


__all__ = ["c_sources", "header_comment", "provenance_lines"]
