"""Live views of the Bench Dragon graph: a Foxglove WebSocket relay and a page of our own."""
