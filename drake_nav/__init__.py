"""drake_nav: Drake-native navigation of a differential-drive robot among moving people.

Implements Chen & Liu, "RRT* Combined with GVO for Real-time Nonholonomic Robot Navigation in
Dynamic Environment": informed RRT* paths, Klancar path following and generalized velocity
obstacles, as Drake systems driving a MultibodyPlant Turtlebot.
"""

from drake_nav.episode import EpisodeResult, run_episode
from drake_nav.params import Params
from drake_nav.scenario import Scenario, ScenarioError, load_scenario, scenario_from_string
from drake_nav.validation import ConfigError

__version__ = "0.1.0"

__all__ = [
    "ConfigError",
    "EpisodeResult",
    "Params",
    "Scenario",
    "ScenarioError",
    "__version__",
    "load_scenario",
    "run_episode",
    "scenario_from_string",
]
