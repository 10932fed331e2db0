"""The asymptotic engine: near-resonance classification and the method of multiple scales to
third (up to fifth) order, with the modulation equations and the approximate solution."""

from ._api import Asymptotic as Asymptotic
from ._api import accuracy as accuracy
from ._api import asymptotic as asymptotic
from ._api import parse_relation as parse_relation
from ._approximate import CompiledSeries as CompiledSeries
from ._approximate import monomials as monomials
from ._expand import frequency_aliases as frequency_aliases
from ._expand import frequency_slopes as frequency_slopes
from ._expand import symbolic_equations as symbolic_equations
from ._labels import ModeLabel as ModeLabel
from ._overlay import OVERLAY_TOLERANCE as OVERLAY_TOLERANCE
from ._overlay import ErrorTally as ErrorTally
from ._overlay import OverlayChunk as OverlayChunk
from ._overlay import OverlayStream as OverlayStream
from ._resonance import Resonance as Resonance
from ._resonance import excitation_frequencies as excitation_frequencies
from ._resonance import mode_names as mode_names
from ._resonance import resonances as resonances
from ._slowflow import SlowFlow as SlowFlow
from ._slowflow import phase_rates as phase_rates
from ._slowflow import symbol_names as symbol_names
from ._validity import VALIDITY_LIMIT as VALIDITY_LIMIT
