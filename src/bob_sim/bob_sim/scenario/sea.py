"""The parameters of a sea that is not ideal (docs/model.md section 9): the buoys' radio and their sensors.
Each defaults to off; with all of them off every result of the ideal model is unchanged, bit for bit."""

from dataclasses import dataclass

from bob_interfaces.params import check_fields, param


@dataclass(frozen=True)
class RadioParams:
    """The radio of every buoy (all off: the ideal radio)."""

    range: float | None = param(None, "r_c: beacons are heard from at most this far (null: unlimited)",
                                unit="model units", low=0.0, optional=True, kind=float)  # fmt: skip
    loss: float = param(0.0, "probability that a beacon in range is lost", low=0.0, high=1.0)
    delay: int = param(0, "largest delay of a beacon (uniform 0..delay)", unit="steps", low=0, high=1000)
    max_age: int = param(0, "a recipient uses a held beacon while at most this old", unit="steps", low=0)

    def __post_init__(self) -> None:
        check_fields(self, "radio.")

    @property
    def ideal(self) -> bool:
        return self.range is None and self.loss == 0.0 and self.delay == 0 and self.max_age == 0


@dataclass(frozen=True)
class SensingParams:
    """Every buoy's sensors (all off: perfect sensing)."""

    pose_sigma: float = param(0.0, "standard deviation of the own-position error, per axis", unit="model units",
                              low=0.0)  # fmt: skip
    p_detect: float = param(1.0, "probability of detecting a target within rho", low=0.0, high=1.0)
    detect_sigma: float = param(0.0, "standard deviation of a detected target's position error, per axis",
                                unit="model units", low=0.0)  # fmt: skip

    def __post_init__(self) -> None:
        check_fields(self, "sensing.")
