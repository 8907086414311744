"""The Fast DDS transport of a fleet's processes: one XML profile per process, in the run directory.

Each profile gives its participant an explicit participant id (no probing for a free one at start-up)
and a shared-memory-only transport whose segment is sized from the fleet: the world's segment must
hold the messages of several steps at once, and each step it writes N inboxes of N - 1 beacon rows.
Fast DDS 2.14 (rmw_fastrtps 8.x, ROS 2 Jazzy) reads the file named by FASTRTPS_DEFAULT_PROFILES_FILE
(FASTDDS_DEFAULT_PROFILES_FILE is read only from Fast DDS 3), and its default participant profile.

Across hosts (`bob-fleet --hosts netns`) a profile has a UDPv4 transport only, on the host's own
address, and discovery as at sea without multicast: every participant listens for discovery on one
unicast locator (its well-known port) and announces itself to the initial peers, the well-known
ports of every other participant of the run at its host's address (`udp_profile_xml`).
"""

from pathlib import Path
from xml.sax.saxutils import escape

from bob_interfaces.beacon import FIELDS
from bob_interfaces.validation import ParameterError

PROFILES_VARIABLE = "FASTRTPS_DEFAULT_PROFILES_FILE"
# Participant ids 0..119 keep a participant's ports (7400 + 250 * domain + 10 + 2 * id, + 1) inside its
# domain's block of 250: a larger id would take a port of the next domain.
MAX_PARTICIPANTS = 120
DEFAULT_SEGMENT = 512 * 1024  # Fast DDS's own default, the floor
MESSAGE_OVERHEAD = 256  # bytes of RTPS, CDR and ROS header around a message's payload (generous)
POSE_BYTES = 7 * 8  # a geometry_msgs Pose
STEPS_IN_FLIGHT = 4  # steps of messages a segment holds at once (slow readers, realtime overlap, resends)
MIB = 1024 * 1024
# Fast DDS's well-known UDP ports: 7400 + 250 * domain + 10 + 2 * participant id (discovery, unicast),
# one more for user data (RTPS 2.2, section 9.6.1.1, with Fast DDS's default gains and offsets).
PORT_BASE, DOMAIN_GAIN, PARTICIPANT_GAIN, META_OFFSET, USER_OFFSET = 7400, 250, 2, 10, 11


def inbox_bytes(agents: int) -> int:
    """One inbox message: N - 1 beacon rows of FIELDS doubles, with its header."""
    return (agents - 1) * FIELDS * 8 + MESSAGE_OVERHEAD


def world_segment_bytes(agents: int, targets: int) -> int:
    """The world's segment: STEPS_IN_FLIGHT steps of everything it writes (inboxes, poses, detections of
    every target, the targets' inputs and the snapshots), in whole MiB, at least Fast DDS's default."""
    per_agent = inbox_bytes(agents) + (POSE_BYTES + MESSAGE_OVERHEAD) + (targets * POSE_BYTES + MESSAGE_OVERHEAD)
    per_target = 3 * MESSAGE_OVERHEAD + (agents + 2 * targets) * POSE_BYTES
    snapshots = 3 * MESSAGE_OVERHEAD + 2 * (agents + targets) * POSE_BYTES
    step = agents * per_agent + targets * per_target + snapshots
    return max(DEFAULT_SEGMENT, -(-STEPS_IN_FLIGHT * step // MIB) * MIB)


def node_segment_bytes(agents_in_process: int) -> int:
    """Any other process's segment: its writes (beacons, commands, modes) are small; Fast DDS's default."""
    return max(DEFAULT_SEGMENT, STEPS_IN_FLIGHT * agents_in_process * 4 * (FIELDS * 8 + MESSAGE_OVERHEAD))


def segment_bytes(process: str, agents: int, targets: int, agents_in_process: int) -> int:
    """The segment of fleet process `process` ("world" or any other) of a fleet of `agents` and `targets`."""
    return world_segment_bytes(agents, targets) if process == "world" else node_segment_bytes(agents_in_process)


def profile_xml(participant_id: int, segment_bytes: int) -> str:
    """A default participant profile: SHM only, this segment size, this participant id."""
    transport = f"<type>SHM</type>\n        <segment_size>{segment_bytes}</segment_size>"
    return _participant_profile(participant_id, "bob_shm", transport)


def _participant_profile(
    participant_id: int, transport_id: str, transport: str, rtps: str = "", extra: str = ""
) -> str:
    """The default participant profile of this id on one user transport (`transport`: its descriptor's
    body), with `rtps` appended to its rtps settings and `extra` profiles after it."""
    _check_id(participant_id)
    name = escape(f"bob_fleet_{participant_id}")
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>{transport_id}</transport_id>
        {transport}
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="{name}" is_default_profile="true">
      <rtps>
        <participantID>{participant_id}</participantID>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>{transport_id}</transport_id>
        </userTransports>{rtps}
      </rtps>
    </participant>{extra}
  </profiles>
</dds>
"""


def _check_id(participant_id: int) -> None:
    if not 0 <= participant_id < MAX_PARTICIPANTS:
        raise ParameterError("participant_id", participant_id, f"an integer in [0, {MAX_PARTICIPANTS - 1}]")


def discovery_port(domain_id: int, participant_id: int) -> int:
    """The UDP port on which a participant listens for discovery (unicast metatraffic)."""
    return PORT_BASE + DOMAIN_GAIN * domain_id + META_OFFSET + PARTICIPANT_GAIN * participant_id


def user_port(domain_id: int, participant_id: int) -> int:
    """The UDP port on which a participant receives user data (unicast)."""
    return PORT_BASE + DOMAIN_GAIN * domain_id + USER_OFFSET + PARTICIPANT_GAIN * participant_id


def _locator(address: str, port: int) -> str:
    return f"<locator><udpv4><address>{escape(address)}</address><port>{port}</port></udpv4></locator>"


def udp_profile_xml(participant_id: int, domain_id: int, address: str, peers: list[tuple[str, int]]) -> str:
    """A default participant profile for a host at `address`: UDPv4 only (no shared memory, no data
    sharing), this participant id, discovery on one unicast locator (no multicast), and the initial peers
    `peers`, each (host address, participant id) of another participant of the run."""
    for _, peer in peers:
        _check_id(peer)
    transport = (
        f"<type>UDPv4</type>\n        <interfaceWhiteList><address>{escape(address)}</address></interfaceWhiteList>"
    )
    initial = "\n".join(f"          {_locator(a, discovery_port(domain_id, p))}" for a, p in peers)
    rtps = f"""
        <defaultUnicastLocatorList>
          {_locator(address, user_port(domain_id, participant_id))}
        </defaultUnicastLocatorList>
        <builtin>
          <metatrafficUnicastLocatorList>
            {_locator(address, discovery_port(domain_id, participant_id))}
          </metatrafficUnicastLocatorList>
          <initialPeersList>
{initial}
          </initialPeersList>
        </builtin>"""
    no_sharing = "<qos><data_sharing><kind>OFF</kind></data_sharing></qos>"
    extra = f"""
    <data_writer profile_name="bob_writer" is_default_profile="true">{no_sharing}</data_writer>
    <data_reader profile_name="bob_reader" is_default_profile="true">{no_sharing}</data_reader>"""
    return _participant_profile(participant_id, "bob_udp", transport, rtps, extra)


def write_profile(directory: Path, name: str, participant_id: int, segment_bytes: int) -> Path:
    """Write `<directory>/<name>.xml`; its path."""
    return _write(directory / f"{name}.xml", profile_xml(participant_id, segment_bytes))


def write_udp_profile(
    directory: Path, name: str, participant_id: int, domain_id: int, address: str, peers: list[tuple[str, int]]
) -> Path:
    """Write `<directory>/<name>.xml`, a profile of `udp_profile_xml`; its path."""
    return _write(directory / f"{name}.xml", udp_profile_xml(participant_id, domain_id, address, peers))


def _write(path: Path, xml: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(xml)
    return path


def with_profile(env: dict[str, str], profile: Path) -> dict[str, str]:
    """`env` for a process that takes its transport from `profile` (and not from FASTDDS_BUILTIN_TRANSPORTS)."""
    out = {k: v for k, v in env.items() if k != "FASTDDS_BUILTIN_TRANSPORTS"}
    out[PROFILES_VARIABLE] = str(profile)
    return out
