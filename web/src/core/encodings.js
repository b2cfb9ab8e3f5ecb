// The stored encodings of tile elements (docs/dataset-format.md, "Encodings"), in the order of
// their ids in tiles.idx. The one table the manifest validator, the static source's index parser
// and the decoder share.
//   q16/q8 values are min + q * (max - min) / levels, with the tile's own min and max.

export const ENCODINGS = Object.freeze([
  Object.freeze({id: 0, name: 'f32', size: 4, dtype: 'float32'}),
  Object.freeze({id: 1, name: 'f16', size: 2, dtype: 'float16'}),
  Object.freeze({id: 2, name: 'q16', size: 2, dtype: 'uint16', levels: 65535}),
  Object.freeze({id: 3, name: 'q8', size: 1, dtype: 'uint8', levels: 255}),
  Object.freeze({id: 4, name: 'u8', size: 1, dtype: 'uint8'}),
]);

export const ENCODING_NAMES = Object.freeze(ENCODINGS.map((e) => e.name));

const BY_NAME = new Map(ENCODINGS.map((e) => [e.name, e]));

/** The encoding named `name`, or undefined. */
export const encodingByName = (name) => BY_NAME.get(name);
