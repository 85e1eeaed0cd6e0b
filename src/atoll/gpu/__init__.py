"""GPU plumbing: device and adapter, WGSL loading, readback, timestamp queries."""
