"""A Model Exchange FMU as a co-simulation component: integrated by the master over each macro step.

The FMU is driven as FMI 2.0's Model Exchange state machine prescribes: after
initialization an event iteration (``fmi2NewDiscreteStates`` until no new discrete
states are needed), then Continuous-Time Mode, where CVODE (fmpy's bundled
SUNDIALS: BDF, a dense Newton solver, so stiff systems are fine) integrates the
continuous states from t_n to t_{n+1} with the FMU's event indicators as its root
functions.  The integration stops at

- a *state event* (an event indicator changes sign; CVODE locates the root),
- a *time event* (``nextEventTime`` of the last event iteration),
- a *step event* (``fmi2CompletedIntegratorStep`` asks for Event Mode),

and the FMU goes through Event Mode (an event iteration, which may reinitialise
states), after which CVODE restarts from the new states.  Inputs are held over
the macro step (zero-order hold, as for a Co-Simulation FMU): a discrete input is
set in Event Mode, which is entered for it at the communication point.
``terminateSimulation`` from an event is the FMU asking to end the run: the macro
step reports fmi2Discard with ``terminate_requested()`` true, as a Co-Simulation
FMU's ``fmi2Terminated`` status does, and the master ends the run as completed.

The relative tolerance is ``run.tolerance``, else the FMU's DefaultExperiment
tolerance, else 1e-6; absolute tolerances are that times the states' nominals.
"""

from __future__ import annotations

__all__ = ["DEFAULT_TOLERANCE", "ModelExchangeStepper"]

DEFAULT_TOLERANCE = 1e-6
_OK, _DISCARD, _ERROR = 0, 2, 3
#: the shortest span CVODE is asked to integrate, relative to max(1, |t|)
_SPAN = 1e-12


class _HeldInputs:
    """CVODE's input hook: inputs are held over the macro step, nothing to apply."""

    def apply(self, time: float) -> None:
        pass

    def event(self, start: float, end: float) -> bool:
        return False


class ModelExchangeStepper:
    """The macro step of one Model Exchange instance (``fmu`` is fmpy's ``FMU2Model``)."""

    def __init__(self, fmu, model_description, tolerance: float | None, discrete_inputs: bool) -> None:
        self.fmu = fmu
        self.nx = model_description.numberOfContinuousStates
        self.nz = model_description.numberOfEventIndicators
        # the run's tolerance, else the FMU's DefaultExperiment one (FMUInstance.tolerance)
        self.tolerance = tolerance or DEFAULT_TOLERANCE
        self.discrete_inputs = discrete_inputs
        self.solver = None
        self.time = 0.0
        self.next_event: float | None = None
        self.terminated = False
        #: the time of every event after initialization (state, time and step events alike)
        self.event_times: list[float] = []
        self.in_event_mode = False
        #: the inputs set inside the macro step: none (held), or an input file's
        #: (:class:`~pyharness.inputs.InputHook`, :meth:`drive`)
        self.inputs = _HeldInputs()

    def drive(self, hook) -> None:
        """Inputs from a file (``hook``, an :class:`~pyharness.inputs.InputHook`): continuous ones
        interpolated inside the step, held ones set at an input event, as fmpy's Model Exchange
        loop does; set before :meth:`initialized`."""
        self.inputs = hook

    # -- FMI 2.0 ME state machine ----------------------------------------------------

    def _event_iteration(self) -> None:
        """Event Mode until the discrete states settle; the next time event is kept."""
        while True:
            needed, terminate, _, _, defined, next_time = self.fmu.newDiscreteStates()
            if terminate:
                self.terminated = True
                break
            if not needed:
                break
        self.next_event = next_time if defined else None

    def initialized(self, time: float) -> None:
        """After fmi2ExitInitializationMode (the FMU is in Event Mode): settle, then integrate."""
        from fmpy.sundials import CVodeSolver

        self.time = time
        self._event_iteration()
        self.fmu.enterContinuousTimeMode()
        self.solver = CVodeSolver(
            nx=self.nx, nz=self.nz,
            get_x=self.fmu.getContinuousStates, set_x=self.fmu.setContinuousStates,
            get_dx=self.fmu.getDerivatives, get_z=self.fmu.getEventIndicators,
            get_nominals=self.fmu.getNominalsOfContinuousStates, set_time=self.fmu.setTime,
            input=self.inputs, startTime=time, relativeTolerance=self.tolerance,
            maxNumSteps=100000)

    def before_inputs(self) -> None:
        """Discrete inputs are set in Event Mode: enter it at the communication point."""
        if self.discrete_inputs and self.solver is not None and not self.in_event_mode:
            self.fmu.enterEventMode()
            self.in_event_mode = True

    def _event(self) -> None:
        if not self.in_event_mode:
            self.fmu.enterEventMode()
        self.in_event_mode = True
        self.event_times.append(self.time)
        self._event_iteration()
        self.fmu.enterContinuousTimeMode()
        self.in_event_mode = False
        self.solver.reset(self.time)

    def _end_inputs(self, start: float) -> int:
        """At the end of the step from ``start``, an input file's values at that time, as fmpy sets
        them before it records: the continuous ones, then an input event for the held ones that
        change."""
        self.inputs.apply(self.time)
        if self.inputs.event(start, self.time):
            self.fmu.enterEventMode()
            self.in_event_mode = True
            self.inputs.apply_held(self.time)
            self._event()
            if self.terminated:
                return _DISCARD
        return _OK

    def do_step(self, time: float, step: float) -> int:
        """Integrate from ``time`` to ``time + step``: fmi2OK, or fmi2Discard when the FMU asks to
        end the run (then ``self.time`` is how far it got)."""
        end = time + step
        if self.in_event_mode:  # discrete inputs were set: settle them first
            self._event()
        if self.terminated:
            return _DISCARD
        self.time = time
        while True:
            target = end if self.next_event is None or self.next_event > end else self.next_event
            # CVODE refuses a span at the resolution of time (an event a rounding before the
            # step's end): there the states stand still and only the time moves on
            if target - self.time > _SPAN * max(1.0, abs(target)):
                state_event, _, reached = self.solver.step(self.time, target)
                # CVODE stops at a root it located, else at the target
                self.time = reached if state_event else target
            else:
                state_event, self.time = False, target
            self.fmu.setTime(self.time)
            step_event, terminate = self.fmu.completedIntegratorStep()
            if terminate:
                self.terminated = True
                return _DISCARD
            time_event = self.next_event is not None and self.time >= self.next_event
            if state_event or time_event or step_event:
                self._event()
                if self.terminated:
                    return _DISCARD
            if self.time >= end:
                return self._end_inputs(time)
