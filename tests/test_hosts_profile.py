"""The Fast DDS profile of a host in a --hosts netns rehearsal, and the hosts' subnet (no root needed)."""

import xml.etree.ElementTree as ET

import pytest

from bob_interfaces.validation import ParameterError
from bob_sim.ros.fleet.dds_profile import discovery_port, udp_profile_xml, user_port
from bob_sim.ros.fleet.netns import HostNetwork, subnet_for

NS = {"f": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}


def test_a_hosts_profile_is_udp_only_on_its_address_with_every_other_participant_as_an_initial_peer() -> None:
    peers = [("10.77.0.1", 0), ("10.77.0.1", 1), ("10.77.0.3", 3)]
    root = ET.fromstring(udp_profile_xml(2, 7, "10.77.0.2", peers))
    assert [t.text for t in root.iterfind(".//f:transport_descriptor/f:type", NS)] == ["UDPv4"]
    assert [a.text for a in root.iterfind(".//f:interfaceWhiteList/f:address", NS)] == ["10.77.0.2"]
    rtps = root.find(".//f:participant/f:rtps", NS)
    assert rtps.find("f:useBuiltinTransports", NS).text == "false" and rtps.find("f:participantID", NS).text == "2"
    assert not [e for e in root.iter() if "Multicast" in e.tag]  # no multicast locator anywhere

    def locators(path: str) -> list[tuple[str, int]]:
        found = rtps.iterfind(f"{path}/f:locator/f:udpv4", NS)
        return [(u.find("f:address", NS).text, int(u.find("f:port", NS).text)) for u in found]

    assert locators("f:builtin/f:metatrafficUnicastLocatorList") == [("10.77.0.2", 7400 + 250 * 7 + 10 + 4)]
    assert locators("f:defaultUnicastLocatorList") == [("10.77.0.2", 7400 + 250 * 7 + 11 + 4)]
    assert locators("f:builtin/f:initialPeersList") == [(a, discovery_port(7, p)) for a, p in peers]
    assert user_port(7, 2) == discovery_port(7, 2) + 1
    sharing = [k.text for k in root.iterfind(".//f:data_sharing/f:kind", NS)]
    assert sharing == ["OFF", "OFF"]  # writers and readers: no shared-memory delivery either


def test_a_peer_with_a_participant_id_out_of_range_is_refused() -> None:
    with pytest.raises(ParameterError, match="participant_id"):
        udp_profile_xml(0, 0, "10.77.0.1", [("10.77.0.2", 120)])


def test_the_subnet_is_sized_from_the_fleet_and_every_host_has_its_own_address() -> None:
    assert subnet_for(4).prefixlen == 24 and subnet_for(300).prefixlen == 16 and subnet_for(4).is_private
    network = HostNetwork(3, prefix="bobfleet-1-2")
    assert list(network.hosts) == ["shore", "buoy1", "buoy2", "buoy3"]
    assert [h.address for h in network.hosts.values()] == ["10.77.0.1", "10.77.0.2", "10.77.0.3", "10.77.0.4"]
    assert network.hosts["buoy2"].namespace == "bobfleet-1-2-buoy2" and network.radio == "bobfleet-1-2-radio"
    assert network.command_on("buoy1", ["true"]) == ["ip", "netns", "exec", "bobfleet-1-2-buoy1", "true"]


def test_hosts_netns_without_root_or_with_a_view_is_refused_naming_the_option(monkeypatch, capsys) -> None:
    from bob_sim.ros.fleet import cli, netns

    small = ["--agents", "2", "--k", "1", "--steps", "5", "--hosts", "netns"]
    monkeypatch.setattr(netns.os, "geteuid", lambda: 1000)
    assert cli.main(small) == 2
    assert "--hosts" in capsys.readouterr().err
    monkeypatch.setattr(netns.os, "geteuid", lambda: 0)
    monkeypatch.setattr(netns.shutil, "which", lambda _name: "/usr/sbin/ip")
    assert cli.main([*small, "--view"]) == 2
    assert "--view" in capsys.readouterr().err
    assert cli.main([*small, "--transport", "builtin-shm"]) == 2
    assert "--transport" in capsys.readouterr().err
