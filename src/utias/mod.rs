//! The UTIAS MRCLAM real-data run: loader and replay.
