"""The signal bus of a run: every value read from an FMU, one NumPy vector, and each component's wiring.

Built once from public data only (the system's connections, the FMUs' variables and
:meth:`~pyharness.fmu.FMUInstance.binding`), like libcosim's execution graph: the bus holds
every connection's source and every recorded variable, one slot each; a component's
:class:`Port` says which slots feed its inputs (with the connections' linear
transformations) and which slots its outputs go to.  Every algorithm
(:mod:`pyharness.algorithm`, :mod:`pyharness.core.stepper`) moves values through it; no
algorithm builds wiring of its own.

Strings have no place in a vector of doubles: they travel beside it, by name, in
:attr:`Bus.strings`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pyharness.errors import InputError
from pyharness.fmu import FMUInstance, IOBinding
from pyharness.inputs import InputTable
from sspsystem.system import Connection, System

__all__ = ["INPUTS", "TEXT_TYPES", "Bus", "Port"]

#: the element name of an input file's slots on the bus (no component has it: SSP names have no '<')
INPUTS = "<inputs>"


@dataclass
class Port:
    """A component's wiring: where its inputs come from, where its outputs go."""

    name: str
    fmu: FMUInstance
    inputs: dict[str, IOBinding]
    input_sources: dict[str, np.ndarray]  # per type: bus indices
    input_factor: dict[str, np.ndarray | None]  # per type: None, no conversion
    input_offset: dict[str, np.ndarray | None]
    outputs: dict[str, IOBinding]
    output_slots: dict[str, np.ndarray]  # per type: bus indices
    #: String inputs, the signals that feed them, String outputs read (connected or recorded)
    string_inputs: list[str]
    string_sources: list[str]
    string_outputs: list[str]
    #: per Real output (in ``outputs["Real"]``'s order): whether a non-finite value of it stops the
    #: run (else it is recorded as it is, and warned about once: :attr:`Bus.nonfinite`)
    output_stops: np.ndarray | None = None

    @property
    def has_strings(self) -> bool:
        return bool(self.string_inputs or self.string_outputs)


#: the types that travel beside the numeric bus, as text (a Binary as hexadecimal)
TEXT_TYPES = ("String", "Binary")
_BITS = {"f": 0, "i": 1, "u": 2}


def _kind(fmus: dict[str, FMUInstance], signal: str, inputs: InputTable | None) -> str:
    """A bus slot's representation: "i"/"u" for an FMI 3.0 Int64/UInt64 (and an input file's column
    that feeds one), else "f"."""
    if signal.startswith(INPUTS + "."):
        signal = signal[len(INPUTS) + 1:]
    instance, _, variable = signal.partition(".")
    info = fmus[instance].variables.get(variable)
    if info is None or not info.wide:
        return "f"
    return "u" if info.fmi_type == "UInt64" else "i"


class Bus:
    """The bus of ``system`` run with ``fmus``, ports in the stepping ``order``, holding the
    ``recorded`` signals (and the ``recorded_strings`` beside it).

    ``nonfinite`` is the run's policy for a non-finite Real output (``run.nonfinite``): ``"stop"``
    (any stops the run), ``"warn"`` (none does), or None, the default: one that flows into an
    input stops the run, one that goes nowhere (only recorded) does not.

    ``inputs`` (an input file, :class:`~pyharness.inputs.InputTable`) feeds the inputs it names as
    a connection would, from slots of its own (``<inputs>.instance.variable``) that
    :meth:`apply_inputs` fills at each communication point."""

    def __init__(self, system: System, fmus: dict[str, FMUInstance], order: list[str], recorded: list[str],
                 recorded_strings: list[str] | None = None, nonfinite: str | None = None,
                 inputs: InputTable | None = None) -> None:
        #: the input file, and its inputs as connections from the file's slots
        self.inputs = inputs
        driven = [] if inputs is None else [Connection(INPUTS, c.signal, *c.signal.split(".", 1))
                                            for c in inputs.columns]
        string_connections = [c for c in system.connections
                              if fmus[c.start_element].variables.get(c.start_connector) is not None
                              and fmus[c.start_element].variables[c.start_connector].type in TEXT_TYPES]
        string_connections += [c for c in driven
                               if fmus[c.end_element].variables[c.end_connector].type in TEXT_TYPES]
        self.recorded_strings = list(recorded_strings or [])
        #: the String signals' current values, by name
        self.strings: dict[str, str] = {}
        self.has_strings = bool(string_connections or self.recorded_strings)
        string_out: dict[str, list[str]] = {name: [] for name in system.components}
        for signal in [c.start for c in string_connections if c not in driven] + self.recorded_strings:
            instance, _, variable = signal.partition(".")
            if variable not in string_out[instance]:
                string_out[instance].append(variable)
        # one slot per connection's source and per recorded variable
        needed: dict[str, list[str]] = {name: [] for name in system.components}
        for c in system.connections:
            if c in string_connections:
                continue
            if c.start_connector not in needed[c.start_element]:
                needed[c.start_element].append(c.start_connector)
        for signal in recorded:
            instance, _, variable = signal.partition(".")
            if instance not in needed:
                raise InputError(f"recorded signal {signal!r}: no component {instance!r}")
            fmus[instance].variable(variable, f"recorded signal {signal!r}")
            if variable not in needed[instance]:
                needed[instance].append(variable)
        #: the bus's signals, ``instance.variable``, in slot order (then the input file's)
        self.signals = [f"{i}.{v}" for i, names in needed.items() for v in names]
        self.signals += [c.start for c in driven if c not in string_connections]
        slot = {s: k for k, s in enumerate(self.signals)}
        #: per slot: "f" a double, "i" an Int64's bits, "u" a UInt64's bits (FMI 3.0's 64-bit integers
        #: travel exactly; the recorder writes them as integers)
        self.kinds = [_kind(fmus, s, inputs) for s in self.signals]
        #: the input file's numeric columns' slots, in its order (InputTable.numbers)
        self.input_slots = np.array([slot[c.start] for c in driven if c not in string_connections], dtype=np.intp)
        self._string_inputs = [c.start for c in driven if c in string_connections]
        #: the values: the bus itself
        self.values = np.zeros(len(self.signals))
        #: Jacobi's copy of the bus at t_n
        self.previous = np.zeros(len(self.signals))
        #: the signals that were not finite where that did not stop the run, and the first time each
        #: was (the engines fill it; the master warns once per signal)
        self.nonfinite: dict[str, float] = {}
        self.nonfinite_policy = nonfinite
        feeding = {c.start for c in system.connections}

        ports = {}
        for name in system.components:
            fmu = fmus[name]
            incoming = [c for c in [*system.connections, *driven]
                        if c.end_element == name and c not in string_connections]
            inputs = fmu.binding([c.end_connector for c in incoming])
            by_input = {c.end_connector: c for c in incoming}
            sources, factors, offsets = {}, {}, {}
            for t, b in inputs.items():
                cs = [by_input[n] for n in b.names]
                sources[t] = np.array([slot[c.start] for c in cs], dtype=np.intp)
                if t == "Wide":  # where each input's integer comes from: a number, or 64 bits
                    b.source_bits[:] = [_BITS[self.kinds[slot[c.start]]] for c in cs]
                converts = any(c.converts for c in cs)
                factors[t] = np.array([c.factor for c in cs]) if converts else None
                offsets[t] = np.array([c.offset for c in cs]) if converts else None
            outputs = fmu.binding(needed[name])
            slots = {t: np.array([slot[f"{name}.{n}"] for n in b.names], dtype=np.intp)
                     for t, b in outputs.items()}
            strings_in = [c for c in string_connections if c.end_element == name]
            real = outputs.get("Real")
            stops = None if real is None else np.array(
                [nonfinite == "stop" or (nonfinite is None and f"{name}.{n}" in feeding) for n in real.names],
                dtype=bool)
            ports[name] = Port(name, fmu, inputs, sources, factors, offsets, outputs, slots,
                               [c.end_connector for c in strings_in], [c.start for c in strings_in],
                               string_out[name], stops)
        #: the components' ports in stepping order
        self.ports = [ports[name] for name in order]
        self.order = list(order)

    def apply_inputs(self, time: float) -> None:
        """The input file's values at ``time`` into its slots (and Strings), before a step from it."""
        if self.inputs is not None:
            if self.input_slots.size:
                self.values[self.input_slots] = self.inputs.numbers(time)
            if self._string_inputs:
                self.strings.update(zip(self._string_inputs, self.inputs.texts(time)))
