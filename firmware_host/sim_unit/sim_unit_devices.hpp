#pragma once
// The simulated office behind HardwareDevices (issue 8): openers that hand HardwareUnit::open the
// simulated unit's own protocol-level devices, so hardware mode's code (the real drivers, the
// hardware unit, its scanout threads) runs in the office end to end:
//   gpio_chip  the SimUnit's SimGpioChip under the name the unit file gives its lines
//              ("gpiochip0"): camera trigger outputs wired to the simulated cameras, and the
//              frame-start input on which the office's edges (with their rate error) arrive;
//   v4l2_node  the SimV4l2Device of the camera whose `device` is that path ("/dev/video0"); its
//              sensor is serviced whenever the driver polls or dequeues, so the frames are the
//              light transport's captures of each exposure;
//   usb        the simulated DLPC350 of the projector with that USB id (in unit-file order when
//              several projectors share the id: each open takes the next one);
//   scanout    a drivers::Scanout per scanout_connector ("DP-1") whose present() unpacks the
//              renderer's packed frame (render/plane_order.hpp) into slot words and shows them
//              in the office for the frame the next vblank starts;
//   libcamera  refused: the simulated cameras are V4L2 nodes.
// Handing them out makes the SimUnit's own drivers let go of them (SimUnit::lendDevices()); its
// next run() takes them back. The SimUnit's fault switches are not applied in hardware mode.
// Errors: a unit file whose GPIO lines the simulated unit cannot wire (two chip names, a
// frame-start line on a camera's line or off the chip), named by file, entry, key and value.
// docs/sim_unit.md, "Hardware mode in the simulated office", has the wiring.
#include <cstdint>
#include <expected>
#include <string>

#include "firmware_host/sim_unit/sim_unit.hpp"
#include "firmware_host/unit/hardware_devices.hpp"

namespace procam::unit {

// Openers for HardwareUnit::open that hand out the simulated unit's own devices by the names
// its unit file gives (gpio chip names, /dev/videoN paths, USB ids, scanout connectors): the
// office seen by the cameras, lit by what the scanouts are given. The SimUnit must outlive
// them and must not run() while a HardwareUnit uses them. The clock is sim.clock().
std::expected<HardwareDevices, std::string> simUnitHardwareDevices(SimUnit& sim);

// The vendor control the simulated sensors take for external-trigger mode (V4L2 has none): what
// HardwareUnitOptions::v4l2_trigger_control (host::HardwareRunOptions::trigger_control) must be
// for the hardware unit's V4L2 driver to trigger them.
std::uint32_t simUnitTriggerControl();

}  // namespace procam::unit
