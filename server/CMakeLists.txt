# cfdtiles-serve and its library (request handling apart from sessions and the listener).
