"""Integrating models: :func:`simulate` (whole runs) and :func:`integrate` (chunks)."""

from ._batch import Batch as Batch
from ._batch import simulate_batch as simulate_batch
from ._compiled import dense_states as dense_states
from ._compiled import jacobian as jacobian
from ._compiled import kernel_parameters as kernel_parameters
from ._compiled import shooting_corrector as shooting_corrector
from ._compiled import variational_stepper as variational_stepper
from ._limits import MAX_STEPS as MAX_STEPS
from ._sections import section as section
from ._sections import stroboscopic as stroboscopic
from ._simulate import BACKENDS as BACKENDS
from ._simulate import MAX_SAMPLES as MAX_SAMPLES
from ._simulate import METHODS as METHODS
from ._simulate import integrate as integrate
from ._simulate import simulate as simulate
from ._simulate import trajectory_from_chunks as trajectory_from_chunks
from ._trajectory import FAILED as FAILED
from ._trajectory import INTERRUPTED as INTERRUPTED
from ._trajectory import SUCCESS as SUCCESS
from ._trajectory import Chunk as Chunk
from ._trajectory import Trajectory as Trajectory
