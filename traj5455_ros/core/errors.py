"""The package's one exception family. Every error it raises on purpose derives from
``Traj5455Error``, and its message is one line naming the field and the problem.

Bad input is an ``InputError``, also a ``ValueError``: catch ``InputError`` to reject any
of it, or the class named for what went wrong. The other layers define their own
``InputError`` classes beside the code that raises them (``ParameterError`` in
``common.parameter_schema``, ``CaseFileError`` in ``cases.case_file``, the gantry's in
``simulation``); ``LifecycleError`` (``runtime.outcome``) is a caller's bug and a
``RuntimeError``; ``CliError`` (``cli.errors``) carries the command line's exit code.
"""


class Traj5455Error(Exception):
    """Base of every error the package raises on purpose."""


class InputError(Traj5455Error, ValueError):
    """Input that cannot be used; the message names the field and the problem."""


class PlanningError(InputError):
    """Input that cannot be interpolated or planned (bad shape, value, or method)."""


class InfeasibleError(PlanningError):
    """Well-formed input for which no timing satisfies the limits."""


class JointNamesError(InputError):
    """A list of joint names that does not match the configured joints: empty, a joint
    listed twice, an unknown one or a missing one."""


class FeedbackError(InputError):
    """A measured joint state that cannot be used (its names or its values)."""


class EvaluationError(InputError):
    """A trajectory evaluated outside its duration or at a derivative it does not have."""
