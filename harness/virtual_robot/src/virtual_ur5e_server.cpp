// The virtual UR5e's construction, stop and public interface (stats, fault injection); the
// threads' work is in server_cycle.cpp, rtde_session.cpp and script_port.cpp.
#include "harness/virtual_robot/virtual_ur5e_server.hpp"

#include <algorithm>
#include <iostream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "server_impl.hpp"

namespace wabench::harness {
namespace {

// Binds one of the server's ports; the error names the port (its role and address) rather than
// the socket layer, so a busy script port does not read as an RTDE failure.
rtde::TcpListener bind_port(const char* role, std::uint16_t port) {
  try {
    return rtde::TcpListener::bind_loopback(port);
  } catch (const rtde::SocketError& e) {
    const std::string where = std::string(role) + " 127.0.0.1:" + std::to_string(port);
    if (e.error_number() != 0) {
      throw std::system_error(e.error_number(), std::generic_category(), where);
    }
    throw std::runtime_error(where + ": " + e.what());
  }
}

}  // namespace

VirtualUr5eServer::Impl::Impl(RobotBackend& backend, VirtualUr5eOptions options)
    : backend_(backend),
      options_(std::move(options)),
      rtde_listener_(bind_port("RTDE port", options_.rtde_port)),
      script_listener_(bind_port("script port", options_.script_port)),
      ports_{rtde_listener_.port(), script_listener_.port()} {
  cycle_.snapshot = backend_.snapshot();
  threads_.cycle = std::thread([this] { cycle_loop(); });
  threads_.rtde = std::thread([this] { rtde_accept_loop(); });
  threads_.script = std::thread([this] { script_loop(); });
}

void VirtualUr5eServer::Impl::stop() {
  std::call_once(stopped_, [this] {
    stop_ = true;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& s : sessions_) {
        close_session_locked(*s);  // the shutdown wakes the session thread's poll at once
      }
    }
    threads_.cycle.join();
    threads_.script.join();
    threads_.rtde.join();  // joins the session threads on its way out
    cv_.notify_all();
  });
}

void VirtualUr5eServer::Impl::log(const std::string& line) const {
  if (options_.log) {
    options_.log(line);
  } else {
    std::cerr << "[virtual UR5e] " << line << '\n';
  }
}

// ---------------------------------------------------------------------------------------------
// Public interface

VirtualUr5eServer::VirtualUr5eServer(RobotBackend& backend, VirtualUr5eOptions options)
    : impl_(std::make_unique<Impl>(backend, std::move(options))) {}

VirtualUr5eServer::~VirtualUr5eServer() {
  stop();
}

void VirtualUr5eServer::stop() {
  impl_->stop();
}

std::uint16_t VirtualUr5eServer::rtde_port() const {
  return impl_->ports_.rtde;
}

std::uint16_t VirtualUr5eServer::script_port() const {
  return impl_->ports_.script;
}

ServerStats VirtualUr5eServer::stats() const {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  return impl_->stats_;
}

bool VirtualUr5eServer::wait_until(const std::function<bool(const ServerStats&)>& predicate,
                                   std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(impl_->mutex_);
  return impl_->cv_.wait_for(lock, timeout, [&] { return predicate(impl_->stats_); });
}

void VirtualUr5eServer::drop_next_packages(int count) {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  for (const auto& s : impl_->sessions_) {
    s->faults.drop_remaining += std::max(count, 0);
  }
}

void VirtualUr5eServer::delay_next_packages(std::chrono::milliseconds delay, int count) {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  for (const auto& s : impl_->sessions_) {
    s->faults.delay_remaining = std::max(count, 0);
    s->faults.delay = std::max(delay, std::chrono::milliseconds{0});
  }
}

void VirtualUr5eServer::disconnect_clients() {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  for (const auto& s : impl_->sessions_) {
    impl_->close_session_locked(*s);
  }
  impl_->log("disconnecting every RTDE client (injected)");
}

void VirtualUr5eServer::protective_stop() {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  impl_->requests_.pstop_requested = true;
  impl_->requests_.pstop_clear_requested = false;
}

void VirtualUr5eServer::clear_protective_stop() {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  impl_->requests_.pstop_requested = false;
  impl_->requests_.pstop_clear_requested = true;
}

void VirtualUr5eServer::set_output_not_found(const std::string& name, bool enabled) {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  if (enabled) {
    impl_->faults_.not_found_outputs.insert(name);
  } else {
    impl_->faults_.not_found_outputs.erase(name);
  }
}

void VirtualUr5eServer::set_input_in_use(const std::string& name, bool enabled) {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  if (enabled) {
    impl_->faults_.in_use_inputs.insert(name);
  } else {
    impl_->faults_.in_use_inputs.erase(name);
  }
}

void VirtualUr5eServer::set_refuse_start(bool enabled) {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  impl_->faults_.refuse_start = enabled;
}

void VirtualUr5eServer::clear_faults() {
  const std::lock_guard<std::mutex> lock(impl_->mutex_);
  impl_->faults_.refuse_start = false;
  for (const auto& s : impl_->sessions_) {
    s->faults.drop_remaining = 0;
    s->faults.delay_remaining = 0;
  }
  impl_->faults_.not_found_outputs.clear();
  impl_->faults_.in_use_inputs.clear();
  impl_->requests_.pstop_requested = false;
  impl_->requests_.pstop_clear_requested = true;
}

}  // namespace wabench::harness
