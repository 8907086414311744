"""The agents' move (MODEL.md phase D): integrate the commanded velocity, clamp to the walls."""

from dataclasses import replace

from bob_agent.strategy import AgentState


def agent_bound(arena: float, wall_margin: float) -> float:
    """Agents' coordinates stay within [-bound, bound]."""
    return arena / 2.0 - wall_margin


def clamp(value: float, bound: float) -> float:
    return min(max(value, -bound), bound)


def move_agent(state: AgentState, bound: float) -> AgentState:
    """x += v, each coordinate clamped; the stored velocity is kept (inertia into the wall)."""
    return replace(state, x=clamp(state.x + state.vx, bound), y=clamp(state.y + state.vy, bound))
