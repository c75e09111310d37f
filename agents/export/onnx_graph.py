"""The ``--format onnx`` export: the whole step as one ONNX graph (opset 17, IR version 8).

:func:`onnx_model` builds the graph of a :class:`~.policy.PolicySpec` in float32 or float64
with ``onnx.helper`` (no torch export involved); its nodes are those of :mod:`.runner`'s step,
batched over the first axis:

========== ====================== =============================================================
name       shape, type            meaning
========== ====================== =============================================================
inputs
obs        (B, N) float           the readings in SI units (layout in the metadata ``obs_names``)
scale      (N,) float             divisor of each reading; defaults to the run's scales (an
                                  initializer: feed it for ``obs_range="adaptive"``)
safe_command () float             command of a faulty step; defaults to the exported one
stack      (B, K*N) float         the last K normalized frames (zeros at reset); only for K > 1
outputs
command    (B,) float             the command (V or N), saturated to the command range
action     (B,) float             the normalized action in [-1, 1]
flags      (B,) int32             1 fault (non-finite reading: safe command), 2 a reading
                                  clipped, 4 the action clipped
stack_out  (B, K*N) float         the frames to feed as ``stack`` next step; only for K > 1
========== ====================== =============================================================

A recurrent policy (RecurrentPPO) has two more inputs ``h`` and ``c`` (B, H), its LSTM state
(zeros at reset), and two more outputs ``h_out`` and ``c_out`` to feed back next step; a faulty
row keeps its state (as the frame stack).

The model's ``metadata_props`` hold ``frictiongym.meta`` (the JSON metadata of the ``.npz``
format: layout, units, command range, flags) and ``frictiongym.provenance`` (run, commit,
scenario, hyperparameters). Needs the ``export`` extra (``pip install 'frictiongym[export]'``).
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from ...envs.spaces import FREQUENCY_REF, OBS_BOUND
from .policy import PolicySpec

#: The ONNX opset of the exported graphs.
OPSET = 17
#: The IR version written (onnxruntime >= 1.14 reads it).
IR_VERSION = 8

_ACT_OPS = {"tanh": "Tanh", "relu": "Relu", "sigmoid": "Sigmoid", "elu": "Elu", "leaky_relu": "LeakyRelu"}


def _onnx() -> Any:
    try:
        import onnx
    except ImportError as exc:
        raise ValueError(f"--format onnx needs the onnx package (pip install 'frictiongym[export]'): {exc}") from None
    return onnx


class _Graph:
    """The nodes and initializers of a graph under construction, in the order they are added
    (``dt`` the computing dtype, ``elem`` its ``TensorProto`` element type)."""

    def __init__(self, dt: np.dtype) -> None:
        from onnx import TensorProto, helper, numpy_helper

        self.helper = helper
        self.numpy_helper = numpy_helper
        self.dt = dt
        self.elem = TensorProto.FLOAT if dt == np.float32 else TensorProto.DOUBLE
        self.inits: list[Any] = []
        self.nodes: list[Any] = []

    def const(self, name: str, value: Any, kind: Any = None) -> str:
        """An initializer ``name`` holding ``value`` (in ``kind``, default the computing dtype)."""
        self.inits.append(self.numpy_helper.from_array(np.asarray(value, dtype=kind or self.dt), name))
        return name

    def node(self, op: str, inputs: list[str], output: str, **attrs: Any) -> str:
        """A node ``op`` of one output, named as its output."""
        self.nodes.append(self.helper.make_node(op, inputs, [output], name=output, **attrs))
        return output

    def value(self, name: str, shape: list[Any], elem: Any = None) -> Any:
        """The value info of a graph input or output."""
        return self.helper.make_tensor_value_info(name, self.elem if elem is None else elem, shape)


def onnx_model(spec: PolicySpec, dtype: Any = np.float32) -> Any:
    """The ``onnx.ModelProto`` of ``spec`` computing in ``dtype`` (float32 or float64)."""
    onnx = _onnx()
    from onnx import TensorProto

    dt = np.dtype(dtype)
    if dt not in (np.dtype(np.float32), np.dtype(np.float64)):
        raise ValueError(f"the ONNX export computes in float32 or float64, got {dt}")
    g = _Graph(dt)
    n = spec.n_obs
    scale = g.const("scale", spec.scale)
    safe = g.const("safe_command", spec.safe_command)
    z, fault_in, clipped = _normalized_readings(g, spec, scale)
    inputs = [g.value("obs", ["batch", n]), g.value("scale", [n]), g.value("safe_command", [])]
    frames = _stacked_frames(g, spec, z, inputs)
    h = frames if spec.lstm is None else _lstm_layer(g, spec, frames, inputs)
    h = _dense_layers(g, spec, h)
    fault, saturated = _command_and_action(g, spec, h, fault_in, safe)
    _flags(g, fault, clipped, saturated)
    outputs = [
        g.value("command", ["batch"]),
        g.value("action", ["batch"]),
        g.value("flags", ["batch"], TensorProto.INT32),
    ]
    _state_outputs(g, spec, fault, frames, outputs)
    return _model(onnx, g, spec, inputs, outputs)


def _normalized_readings(g: _Graph, spec: PolicySpec, scale: str) -> tuple[str, str, str]:
    """The readings logged (frequency), divided by ``scale``, checked, clipped to +-OBS_BOUND and
    normalized: ``(z, fault_in, clipped)``, this step's frame and the rows with a non-finite or
    a clipped reading."""
    x = "obs"
    if spec.log_entry.any():
        logged = g.node("Log", [g.node("Div", ["obs", g.const("log_ref", FREQUENCY_REF)], "obs_over_ref")], "log_obs")
        x = g.node("Where", [g.const("log_entry", spec.log_entry, np.bool_), logged, "obs"], "obs_log")
    y = g.node("Div", [x, scale], "scaled")
    bad = g.node("Or", [g.node("IsNaN", [y], "scaled_nan"), g.node("IsInf", [y], "scaled_inf")], "scaled_bad")
    any_bad = g.node("ReduceMax", [g.node("Cast", [bad], "scaled_bad_f", to=g.elem)], "fault_f", axes=[1], keepdims=0)
    half = g.const("half", 0.5)
    fault_in = g.node("Greater", [any_bad, half], "fault_in")
    bound = g.const("bound", OBS_BOUND)
    over = g.node("Greater", [g.node("Abs", [y], "scaled_abs"), bound], "over")
    any_over = g.node("ReduceMax", [g.node("Cast", [over], "over_f", to=g.elem)], "clipped_f", axes=[1], keepdims=0)
    clipped = g.node("Greater", [any_over, half], "clipped")
    yc = g.node("Clip", [y, g.const("neg_bound", -OBS_BOUND), bound], "scaled_clipped")
    centred = g.node("Sub", [yc, g.const("obs_mean", spec.obs_mean)], "centred")
    z = g.node("Div", [centred, g.const("obs_std", spec.obs_std)], "z")
    if spec.obs_clip is not None:
        z = g.node("Clip", [z, g.const("neg_clip", -spec.obs_clip), g.const("clip", spec.obs_clip)], "z_clipped")
    return z, fault_in, clipped


def _stacked_frames(g: _Graph, spec: PolicySpec, z: str, inputs: list[Any]) -> str:
    """The network's input: the older frames of the ``stack`` input (K > 1), then ``z``."""
    n, k = spec.n_obs, spec.frame_stack
    if k <= 1:
        return z
    older = g.node(
        "Slice",
        [
            "stack",
            g.const("slice_start", [n], np.int64),
            g.const("slice_end", [k * n], np.int64),
            g.const("slice_axis", [1], np.int64),
        ],
        "older",
    )
    frames = g.node("Concat", [older, z], "frames", axis=1)
    inputs.append(g.value("stack", ["batch", k * n]))
    return frames


def _lstm_layer(g: _Graph, spec: PolicySpec, frames: str, inputs: list[Any]) -> str:
    """The LSTM (torch's gates i, f, g, o) from the ``h``, ``c`` inputs: its new output ``h_new``
    (and cell state ``c_new``)."""
    assert spec.lstm is not None
    lstm, hid = spec.lstm, spec.lstm.hidden
    inputs += [g.value("h", ["batch", hid]), g.value("c", ["batch", hid])]
    gx = g.node(
        "Gemm",
        [frames, g.const("lstm_wih", lstm.weight_ih), g.const("lstm_b", lstm.bias_ih + lstm.bias_hh)],
        "gates_x",
        transB=1,
    )
    gates = g.node("Add", [gx, g.node("MatMul", ["h", g.const("lstm_whh_t", lstm.weight_hh.T)], "gates_h")], "gates")
    parts = ["gate_i", "gate_f", "gate_g", "gate_o"]
    g.nodes.append(
        g.helper.make_node(
            "Split", [gates, g.const("lstm_split", [hid] * 4, np.int64)], parts, name="gates_split", axis=1
        )
    )
    c_new = g.node(
        "Add",
        [
            g.node("Mul", [g.node("Sigmoid", ["gate_f"], "sig_f"), "c"], "fc"),
            g.node("Mul", [g.node("Sigmoid", ["gate_i"], "sig_i"), g.node("Tanh", ["gate_g"], "tanh_g")], "ig"),
        ],
        "c_new",
    )
    return g.node("Mul", [g.node("Sigmoid", ["gate_o"], "sig_o"), g.node("Tanh", [c_new], "tanh_c")], "h_new")


def _dense_layers(g: _Graph, spec: PolicySpec, h: str) -> str:
    """The MLP: each dense layer and its activation."""
    for i, d in enumerate(spec.layers):
        h = g.node("Gemm", [h, g.const(f"w{i}", d.weight), g.const(f"b{i}", d.bias)], f"dense{i}", transB=1)
        if d.activation in ("elu", "leaky_relu"):
            h = g.node(_ACT_OPS[d.activation], [h], f"act{i}", alpha=float(d.alpha))
        elif d.activation != "identity":
            h = g.node(_ACT_OPS[d.activation], [h], f"act{i}")
    return h


def _command_and_action(g: _Graph, spec: PolicySpec, h: str, fault_in: str, safe: str) -> tuple[str, str]:
    """The ``command`` (V or N) and ``action`` outputs from the network's output ``h``, the safe
    command on a faulty row: ``(fault, saturated)``, the rows' fault and saturation."""
    a = g.node("Reshape", [h, g.const("flat", [-1], np.int64)], "action_raw")
    a_bad = g.node("Or", [g.node("IsNaN", [a], "action_nan"), g.node("IsInf", [a], "action_inf")], "action_bad")
    fault = g.node("Or", [fault_in, a_bad], "fault")
    one = g.const("one", 1.0)
    saturated = g.node(
        "Or",
        [g.node("Greater", [a, one], "above"), g.node("Less", [a, g.const("minus_one", -1.0)], "below")],
        "saturated",
    )
    ac = g.node("Clip", [a, "minus_one", one], "action_clipped")
    u_min, u_max = g.const("u_min", spec.u_min), g.const("u_max", spec.u_max)
    span = g.const("u_span", spec.u_max - spec.u_min)
    half_a = g.node("Mul", ["half", g.node("Add", [ac, one], "a_plus_one")], "half_a")
    u = g.node("Add", [u_min, g.node("Mul", [half_a, span], "du")], "u")
    u = g.node("Clip", [u, u_min, u_max], "u_saturated")
    g.node("Where", [fault, safe, u], "command")
    safe_2du = g.node("Mul", [g.const("two", 2.0), g.node("Sub", [safe, u_min], "safe_du")], "safe_2du")
    safe_action = g.node("Sub", [g.node("Div", [safe_2du, span], "safe_q"), one], "safe_action")
    g.node("Where", [fault, safe_action, ac], "action")
    return fault, saturated


def _flags(g: _Graph, fault: str, clipped: str, saturated: str) -> None:
    """The ``flags`` output: 1 fault, else 2 a reading clipped plus 4 the action clipped."""
    from onnx import TensorProto

    i32 = TensorProto.INT32
    clipped_bit = g.node(
        "Mul", [g.node("Cast", [clipped], "clipped_i", to=i32), g.const("bit_clipped", 2, np.int32)], "clipped_bit"
    )
    sat_bit = g.node(
        "Mul", [g.node("Cast", [saturated], "saturated_i", to=i32), g.const("bit_saturated", 4, np.int32)], "sat_bit"
    )
    bits = g.node("Add", [clipped_bit, sat_bit], "bits")
    g.node("Where", [fault, g.const("bit_fault", 1, np.int32), bits], "flags")


def _state_outputs(g: _Graph, spec: PolicySpec, fault: str, frames: str, outputs: list[Any]) -> None:
    """``stack_out`` (K > 1) and ``h_out``, ``c_out`` (LSTM): the new state, the old one on a faulty row."""
    n, k = spec.n_obs, spec.frame_stack
    if k > 1 or spec.lstm is not None:
        keep = g.node("Unsqueeze", [fault, g.const("axis1", [1], np.int64)], "fault_col")
    if k > 1:
        g.node("Where", [keep, "stack", frames], "stack_out")
        outputs.append(g.value("stack_out", ["batch", k * n]))
    if spec.lstm is not None:
        g.node("Where", [keep, "h", "h_new"], "h_out")
        g.node("Where", [keep, "c", "c_new"], "c_out")
        outputs += [g.value("h_out", ["batch", spec.lstm.hidden]), g.value("c_out", ["batch", spec.lstm.hidden])]


def _model(onnx: Any, g: _Graph, spec: PolicySpec, inputs: list[Any], outputs: list[Any]) -> Any:
    """The checked model of the graph, with its opset, IR version and metadata."""
    helper = g.helper
    graph = helper.make_graph(g.nodes, "frictiongym_policy", inputs, outputs, initializer=g.inits)
    model = helper.make_model(
        graph,
        opset_imports=[helper.make_opsetid("", OPSET)],
        producer_name="frictiongym",
        doc_string="frictiongym policy: the rig's readings (SI) to the actuator command; see frictiongym.meta",
    )
    model.ir_version = IR_VERSION
    meta = {**spec.meta(), "opset": OPSET, "dtype": g.dt.name}
    helper.set_model_props(
        model,
        {
            "frictiongym.meta": json.dumps(meta, default=str),
            "frictiongym.provenance": json.dumps(spec.metadata, default=str),
        },
    )
    onnx.checker.check_model(model)
    return model


class OnnxPolicy:
    """An exported ONNX policy in onnxruntime with its frame stack: ``step(readings) -> (command, flags)``
    as :class:`~.runner.NumpyPolicy` (``batch`` rows stepped together)."""

    def __init__(self, path: Any, batch: int = 1) -> None:
        try:
            import onnxruntime as ort
        except ImportError as exc:
            raise ValueError(
                f"running an ONNX policy needs onnxruntime (pip install 'frictiongym[export]'): {exc}"
            ) from None
        options = ort.SessionOptions()
        options.log_severity_level = 3  # the overridable initializers (scale, safe_command) are meant
        options.intra_op_num_threads = 1
        options.inter_op_num_threads = 1
        self.session = ort.InferenceSession(str(path), sess_options=options, providers=["CPUExecutionProvider"])
        props = self.session.get_modelmeta().custom_metadata_map
        self.meta = json.loads(props["frictiongym.meta"])
        self.dtype = np.dtype(self.meta["dtype"])
        self.n_obs = len(self.meta["obs_names"])
        self.n_stack = int(self.meta["frame_stack"])
        self.batch = batch
        self.feeds: dict[str, np.ndarray] = {}
        self.outputs = [o.name for o in self.session.get_outputs()]
        self.stack = np.zeros((batch, self.n_stack * self.n_obs), self.dtype)
        self.hidden = int(self.meta.get("lstm_hidden") or 0)
        self.h = np.zeros((batch, self.hidden), self.dtype)
        self.c = np.zeros((batch, self.hidden), self.dtype)
        self.action = np.zeros(batch, self.dtype)

    def reset(self, rows: Any = None) -> None:
        """Zero the frame stack (all rows, or the boolean mask / indices ``rows``)."""
        sel = slice(None) if rows is None else rows
        self.stack[sel] = 0.0
        self.h[sel] = 0.0
        self.c[sel] = 0.0

    def set_scale(self, scale: Any) -> None:
        """Feed ``scale`` (the divisors, e.g. the adaptive ones of the rig's tone) from now on."""
        self.feeds["scale"] = np.asarray(scale, dtype=self.dtype)

    def step(self, readings: Any) -> tuple[Any, Any]:
        r = np.asarray(readings, dtype=self.dtype)
        single = r.ndim == 1
        feeds = {"obs": r.reshape(self.batch, self.n_obs), **self.feeds}
        if self.n_stack > 1:
            feeds["stack"] = self.stack
        if self.hidden:
            feeds["h"], feeds["c"] = self.h, self.c
        out = dict(zip(self.outputs, self.session.run(self.outputs, feeds), strict=True))
        command, self.action, flags = out["command"], out["action"], out["flags"]
        if self.n_stack > 1:
            self.stack = out["stack_out"]
        if self.hidden:
            self.h, self.c = out["h_out"], out["c_out"]
        return (command[0], int(flags[0])) if single else (command, flags)


__all__ = ["IR_VERSION", "OPSET", "OnnxPolicy", "onnx_model"]
