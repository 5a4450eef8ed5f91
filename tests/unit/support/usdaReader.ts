// A small .usda reader for the tests, written from the text format (not from the writer): a tokenizer and a
// recursive-descent parser for layer metadata, prims (def/over/class, nested), their metadata blocks and
// attributes (variability, type, array-ness, namespaced names, value, metadata such as interpolation). Values:
// numbers (inf, -inf, nan too), strings, identifiers (tokens like None), tuples and arrays as JS arrays.
// Enough to check what an exporter wrote; no relationships, time samples, variants or composition arcs.

export type UsdValue = number | string | UsdValue[];

export interface UsdMetadataEntry {
  listOp?: 'prepend' | 'append' | 'delete' | 'add' | 'reorder';
  value: UsdValue;
}
export type UsdMetadata = Record<string, UsdMetadataEntry>;

export interface UsdAttribute {
  name: string;
  /** Scalar type name: 'float3', 'point3f', 'int', 'token', … */
  typeName: string;
  isArray: boolean;
  variability: 'varying' | 'uniform';
  custom: boolean;
  value: UsdValue | undefined;
  metadata: UsdMetadata;
}

export interface UsdPrim {
  specifier: 'def' | 'over' | 'class';
  typeName: string | undefined;
  name: string;
  path: string;
  metadata: UsdMetadata;
  attributes: Map<string, UsdAttribute>;
  children: UsdPrim[];
}

export interface UsdLayer {
  version: string;
  metadata: UsdMetadata;
  prims: UsdPrim[];
}

type Token =
  | { kind: 'punct'; text: string }
  | { kind: 'ident'; text: string }
  | { kind: 'number'; text: string; value: number }
  | { kind: 'string'; text: string }
  | { kind: 'path'; text: string };

const PUNCT = new Set(['(', ')', '[', ']', '{', '}', '=', ',', ';']);

function tokenize(text: string): Token[] {
  const tokens: Token[] = [];
  let i = 0;
  const fail = (what: string): never => {
    const line = text.slice(0, i).split('\n').length;
    throw new SyntaxError(`usda: ${what} at line ${line}`);
  };
  while (i < text.length) {
    const ch = text[i];
    if (ch === ' ' || ch === '\t' || ch === '\r' || ch === '\n') {
      i++;
    } else if (ch === '#') {
      while (i < text.length && text[i] !== '\n') i++;
    } else if (PUNCT.has(ch)) {
      tokens.push({ kind: 'punct', text: ch });
      i++;
    } else if (ch === '"' || ch === "'") {
      const triple = text.startsWith(ch.repeat(3), i);
      const close = triple ? ch.repeat(3) : ch;
      i += close.length;
      let out = '';
      while (!text.startsWith(close, i)) {
        if (i >= text.length || (!triple && text[i] === '\n')) fail('unterminated string');
        if (text[i] === '\\') {
          const e = text[i + 1];
          out += e === 'n' ? '\n' : e === 't' ? '\t' : e;
          i += 2;
        } else {
          out += text[i++];
        }
      }
      i += close.length;
      tokens.push({ kind: 'string', text: out });
    } else if (ch === '<') {
      const end = text.indexOf('>', i);
      if (end < 0) fail('unterminated path');
      tokens.push({ kind: 'path', text: text.slice(i + 1, end) });
      i = end + 1;
    } else {
      const number = /^-?(?:inf|nan|(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)(?![\w:])/.exec(text.slice(i, i + 64));
      if (number) {
        const t = number[0];
        const value = t === 'inf' ? Infinity : t === '-inf' ? -Infinity : t.endsWith('nan') ? NaN : Number(t);
        tokens.push({ kind: 'number', text: t, value });
        i += t.length;
        continue;
      }
      const ident = /^[A-Za-z_][\w:.]*/.exec(text.slice(i, i + 256));
      if (!ident) fail(`unexpected character '${ch}'`);
      tokens.push({ kind: 'ident', text: ident![0] });
      i += ident![0].length;
    }
  }
  return tokens;
}

const LIST_OPS = new Set(['prepend', 'append', 'delete', 'add', 'reorder']);

class Parser {
  private at = 0;
  constructor(private readonly tokens: Token[]) {}

  peek(offset = 0): Token | undefined {
    return this.tokens[this.at + offset];
  }
  private isPunct(text: string, offset = 0): boolean {
    const t = this.peek(offset);
    return t?.kind === 'punct' && t.text === text;
  }
  private next(): Token {
    const t = this.tokens[this.at++];
    if (!t) throw new SyntaxError('usda: unexpected end of file');
    return t;
  }
  private expectPunct(text: string): void {
    const t = this.next();
    if (t.kind !== 'punct' || t.text !== text) throw new SyntaxError(`usda: expected '${text}', got '${t.text}'`);
  }
  private expectKind<K extends Token['kind']>(kind: K): Extract<Token, { kind: K }> {
    const t = this.next();
    if (t.kind !== kind) throw new SyntaxError(`usda: expected a ${kind}, got '${t.text}'`);
    return t as Extract<Token, { kind: K }>;
  }
  get done(): boolean {
    return this.at >= this.tokens.length;
  }

  value(): UsdValue {
    const t = this.next();
    if (t.kind === 'number') return t.value;
    if (t.kind === 'string' || t.kind === 'ident' || t.kind === 'path') return t.text;
    if (t.text === '(' || t.text === '[') {
      const close = t.text === '(' ? ')' : ']';
      const items: UsdValue[] = [];
      while (!this.isPunct(close)) {
        items.push(this.value());
        if (!this.isPunct(close)) this.expectPunct(',');
      }
      this.next();
      return items;
    }
    throw new SyntaxError(`usda: unexpected '${t.text}' where a value belongs`);
  }

  /** `( key = value … )`, a bare string being the `comment`; separators are newlines (skipped) or ';'. */
  metadata(): UsdMetadata {
    const out: UsdMetadata = {};
    this.expectPunct('(');
    while (!this.isPunct(')')) {
      if (this.isPunct(';')) {
        this.next();
        continue;
      }
      const first = this.next();
      if (first.kind === 'string') {
        out.comment = { value: first.text };
        continue;
      }
      if (first.kind !== 'ident') throw new SyntaxError(`usda: bad metadata entry '${first.text}'`);
      let listOp: UsdMetadataEntry['listOp'];
      let key = first.text;
      if (LIST_OPS.has(key) && this.peek()?.kind === 'ident') {
        listOp = key as UsdMetadataEntry['listOp'];
        key = this.expectKind('ident').text;
      }
      this.expectPunct('=');
      out[key] = listOp ? { listOp, value: this.value() } : { value: this.value() };
    }
    this.next();
    return out;
  }

  prim(parentPath: string): UsdPrim {
    const specifier = this.expectKind('ident').text;
    if (specifier !== 'def' && specifier !== 'over' && specifier !== 'class') throw new SyntaxError(`usda: bad specifier '${specifier}'`);
    const typeName = this.peek()?.kind === 'ident' ? this.expectKind('ident').text : undefined;
    const name = this.expectKind('string').text;
    const path = `${parentPath}/${name}`;
    const metadata = this.isPunct('(') ? this.metadata() : {};
    const prim: UsdPrim = { specifier, typeName, name, path, metadata, attributes: new Map(), children: [] };
    this.expectPunct('{');
    while (!this.isPunct('}')) {
      if (this.isPunct(';')) {
        this.next();
        continue;
      }
      const head = this.peek();
      if (head?.kind === 'ident' && (head.text === 'def' || head.text === 'over' || head.text === 'class')) {
        prim.children.push(this.prim(path));
      } else {
        const attribute = this.attribute();
        if (prim.attributes.has(attribute.name)) throw new SyntaxError(`usda: ${path}.${attribute.name} defined twice`);
        prim.attributes.set(attribute.name, attribute);
      }
    }
    this.next();
    return prim;
  }

  attribute(): UsdAttribute {
    let custom = false;
    let variability: UsdAttribute['variability'] = 'varying';
    let word = this.expectKind('ident').text;
    if (word === 'custom') {
      custom = true;
      word = this.expectKind('ident').text;
    }
    if (word === 'uniform' || word === 'varying') {
      variability = word;
      word = this.expectKind('ident').text;
    }
    const typeName = word;
    let isArray = false;
    if (this.isPunct('[') && this.isPunct(']', 1)) {
      this.next();
      this.next();
      isArray = true;
    }
    const name = this.expectKind('ident').text;
    let value: UsdValue | undefined;
    if (this.isPunct('=')) {
      this.next();
      value = this.value();
    }
    const metadata = this.isPunct('(') ? this.metadata() : {};
    return { name, typeName, isArray, variability, custom, value, metadata };
  }
}

export function parseUsda(text: string): UsdLayer {
  const header = /^#usda (\S+)[^\n]*(?:\n|$)/.exec(text);
  if (!header) throw new SyntaxError('usda: the first line must be "#usda <version>"');
  const parser = new Parser(tokenize(text.slice(header[0].length)));
  const layer: UsdLayer = { version: header[1], metadata: {}, prims: [] };
  if (!parser.done) {
    // Layer metadata is a '(' block before the first prim.
    if (parser.peek()?.kind === 'punct') layer.metadata = parser.metadata();
  }
  while (!parser.done) layer.prims.push(parser.prim(''));
  return layer;
}

/** Every prim of the layer, depth first. */
export function allPrims(layer: UsdLayer): UsdPrim[] {
  const out: UsdPrim[] = [];
  const walk = (prim: UsdPrim) => {
    out.push(prim);
    prim.children.forEach(walk);
  };
  layer.prims.forEach(walk);
  return out;
}

export function findPrim(layer: UsdLayer, path: string): UsdPrim | undefined {
  return allPrims(layer).find((p) => p.path === path);
}
