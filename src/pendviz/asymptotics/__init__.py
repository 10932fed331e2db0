"""The asymptotic (multiple-scales) tools. So far: the classification of near-resonances."""

from ._resonance import Resonance as Resonance
from ._resonance import excitation_frequencies as excitation_frequencies
from ._resonance import mode_names as mode_names
from ._resonance import resonances as resonances
